<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="AmbController" instantiationToken="{8cdfed07-fdf2-cd4e-38a1-8527af78c657}" description="Four-axis 6th-order AMB controller (axes y1, y4, z1, z4): bearing displacements [m] in, coil control currents [A] and the 24 controller states out; exact zero-order-hold step" generationTool="fmi-export 0.1.0" version="0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="AmbController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1/s2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="1/s3">
      <BaseUnit s="-3"/>
    </Unit>
    <Unit name="1/s4">
      <BaseUnit s="-4"/>
    </Unit>
    <Unit name="1/s5">
      <BaseUnit s="-5"/>
    </Unit>
    <Unit name="1/s6">
      <BaseUnit s="-6"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="A/V">
      <BaseUnit kg="-1" m="-2" s="3" A="2"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="V/m">
      <BaseUnit kg="1" m="1" s="-3" A="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Model events: initialization, derived parameters, reset"/>
    <Category name="logStatusWarning" description="Messages with status Warning"/>
    <Category name="logStatusDiscard" description="Messages with status Discard"/>
    <Category name="logStatusError" description="Messages with status Error (always reported)"/>
    <Category name="logStatusFatal" description="Messages with status Fatal (always reported)"/>
    <Category name="logCalls" description="Trace of every FMI function call"/>
    <Category name="logAll" description="All categories"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="0.1" stepSize="0.0001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="a0" valueReference="1" description="Denominator coefficient a0 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed" unit="1/s6" start="6.027620186650283e18"/>
    <Float64 name="a1" valueReference="2" description="Denominator coefficient a1 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed" unit="1/s5" start="1.2062355229108042e19"/>
    <Float64 name="a2" valueReference="3" description="Denominator coefficient a2 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed" unit="1/s4" start="1.4231744593481874e16"/>
    <Float64 name="a3" valueReference="4" description="Denominator coefficient a3 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed" unit="1/s3" start="4.066220244989769e12"/>
    <Float64 name="a4" valueReference="5" description="Denominator coefficient a4 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed" unit="1/s2" start="5.2637545853419805e8"/>
    <Float64 name="a5" valueReference="6" description="Denominator coefficient a5 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed" unit="1/s" start="37359.78947446201"/>
    <Float64 name="c0" valueReference="7" description="Numerator coefficient c0 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed" unit="1/s6" start="-1.0849716335970509e19"/>
    <Float64 name="c1" valueReference="8" description="Numerator coefficient c1 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed" unit="1/s5" start="-2.524970096187803e18"/>
    <Float64 name="c2" valueReference="9" description="Numerator coefficient c2 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed" unit="1/s4" start="-2.537025336561104e16"/>
    <Float64 name="c3" valueReference="10" description="Numerator coefficient c3 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed" unit="1/s3" start="-1.2055240373300566e13"/>
    <Float64 name="c4" valueReference="11" description="Numerator coefficient c4 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed" unit="1/s2" start="0"/>
    <Float64 name="c5" valueReference="12" description="Numerator coefficient c5 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed" unit="1/s" start="0"/>
    <Float64 name="sensor_gain_v_m" valueReference="13" description="Sensor gain ks (in B of Eq. 8), Table 2; all four axes; non-zero" causality="parameter" variability="fixed" unit="V/m" start="19000"/>
    <Float64 name="amplifier_gain_a_v" valueReference="14" description="Power amplifier gain kp: control current = kp * controller voltage, Table 2; all four axes" causality="parameter" variability="fixed" unit="A/V" start="-0.25"/>
    <Int32 name="excitation_kind" valueReference="15" description="Built-in test-signal generator (ISO 14839-3 excitation): 0 off, 1 multisine (random phases), 2 logarithmic sweep, 3 PRBS; periodic in excitation_period_s" causality="parameter" variability="fixed" start="0" min="0" max="3"/>
    <Int32 name="excitation_axis" valueReference="16" description="Axis the generator drives: 0 y1, 1 y4, 2 z1, 3 z4 (when excitation_axes is 0)" causality="parameter" variability="fixed" start="0" min="0" max="3"/>
    <Int32 name="excitation_axes" valueReference="24" description="Several axes at once (multisine only): sum of 1 y1, 2 y4, 4 z1, 8 z4; the lines are dealt to them in turn from the lowest, so each line is excited on one axis, each axis&apos; signal at excitation_amplitude_a peak; 0: excitation_axis alone [1]" causality="parameter" variability="fixed" start="0" min="0" max="15"/>
    <Int32 name="excitation_lines" valueReference="17" description="Multisine: at most this many lines, harmonics of 1/excitation_period_s in the band (log-spaced when the band holds more) [1]" causality="parameter" variability="fixed" start="200" min="1"/>
    <UInt64 name="excitation_seed" valueReference="18" description="Seed of the multisine phases and of the PRBS start state [1]" causality="parameter" variability="fixed" start="1"/>
    <Float64 name="excitation_amplitude_a" valueReference="19" description="Peak of the generated test current; at most current_limit_a" causality="parameter" variability="fixed" unit="A" start="0.02"/>
    <Float64 name="excitation_f_min_hz" valueReference="20" description="Lower edge of the excited band (sweep start)" causality="parameter" variability="fixed" unit="Hz" start="5"/>
    <Float64 name="excitation_f_max_hz" valueReference="21" description="Upper edge of the excited band (sweep end; PRBS clock &gt;= 2.5 times it)" causality="parameter" variability="fixed" unit="Hz" start="2000"/>
    <Float64 name="excitation_period_s" valueReference="22" description="Period of the test signal: lines on multiples of 1/period; a whole number of communication steps for leakage-free averaging" causality="parameter" variability="fixed" unit="s" start="1"/>
    <Float64 name="current_limit_a" valueReference="23" description="Largest test-current peak accepted: the bias current ib (Table 2), beyond which one magnet&apos;s coil current would turn negative" causality="parameter" variability="fixed" unit="A" start="0.307"/>
    <Float64 name="bearing_y1" valueReference="100" description="Measured rotor displacement at the y1 bearing sensor (held constant over each step)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="bearing_y4" valueReference="101" description="Measured rotor displacement at the y4 bearing sensor (held constant over each step)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="bearing_z1" valueReference="102" description="Measured rotor displacement at the z1 bearing sensor (held constant over each step)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="bearing_z4" valueReference="103" description="Measured rotor displacement at the z4 bearing sensor (held constant over each step)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="excitation_y1" valueReference="110" description="External test current added to the y1 control current (ISO 14839-3 injection point: controller output); passes straight to current_y1" causality="input" variability="continuous" unit="A" start="0"/>
    <Float64 name="excitation_y4" valueReference="111" description="External test current added to the y4 control current (ISO 14839-3 injection point: controller output); passes straight to current_y4" causality="input" variability="continuous" unit="A" start="0"/>
    <Float64 name="excitation_z1" valueReference="112" description="External test current added to the z1 control current (ISO 14839-3 injection point: controller output); passes straight to current_z1" causality="input" variability="continuous" unit="A" start="0"/>
    <Float64 name="excitation_z4" valueReference="113" description="External test current added to the z4 control current (ISO 14839-3 injection point: controller output); passes straight to current_z4" causality="input" variability="continuous" unit="A" start="0"/>
    <Float64 name="current_y1" valueReference="200" description="Control current of the y1 bearing coil, kp (c~5 x1 + ... + c~0 x6) from the state at the end of the step, plus injected_y1" causality="output" variability="continuous" unit="A"/>
    <Float64 name="current_y4" valueReference="201" description="Control current of the y4 bearing coil, kp (c~5 x1 + ... + c~0 x6) from the state at the end of the step, plus injected_y4" causality="output" variability="continuous" unit="A"/>
    <Float64 name="current_z1" valueReference="202" description="Control current of the z1 bearing coil, kp (c~5 x1 + ... + c~0 x6) from the state at the end of the step, plus injected_z1" causality="output" variability="continuous" unit="A"/>
    <Float64 name="current_z4" valueReference="203" description="Control current of the z4 bearing coil, kp (c~5 x1 + ... + c~0 x6) from the state at the end of the step, plus injected_z4" causality="output" variability="continuous" unit="A"/>
    <Float64 name="injected_y1" valueReference="210" description="Test current injected on the y1 axis: excitation_y1 plus the built-in generator at the current time (0 when off); current_y1 / injected_y1 is the sensitivity function" causality="output" variability="continuous" unit="A"/>
    <Float64 name="injected_y4" valueReference="211" description="Test current injected on the y4 axis: excitation_y4 plus the built-in generator at the current time (0 when off); current_y4 / injected_y4 is the sensitivity function" causality="output" variability="continuous" unit="A"/>
    <Float64 name="injected_z1" valueReference="212" description="Test current injected on the z1 axis: excitation_z1 plus the built-in generator at the current time (0 when off); current_z1 / injected_z1 is the sensitivity function" causality="output" variability="continuous" unit="A"/>
    <Float64 name="injected_z4" valueReference="213" description="Test current injected on the z4 axis: excitation_z4 plus the built-in generator at the current time (0 when off); current_z4 / injected_z4 is the sensitivity function" causality="output" variability="continuous" unit="A"/>
    <Float64 name="x_y1_1" valueReference="300" description="Controller state 1 of axis y1: d^5 w / d tau^5 in normalised time tau = w0 t, w0 = a0^(1/6) (x1&apos; = w0 (ks y - a~5 x1 - ... - a~0 x6); physical-time state = this / w0^1); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y1_2" valueReference="301" description="Controller state 2 of axis y1: d^4 w / d tau^4 in normalised time tau = w0 t, w0 = a0^(1/6) (x2&apos; = w0 x1; physical-time state = this / w0^2); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y1_3" valueReference="302" description="Controller state 3 of axis y1: d^3 w / d tau^3 in normalised time tau = w0 t, w0 = a0^(1/6) (x3&apos; = w0 x2; physical-time state = this / w0^3); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y1_4" valueReference="303" description="Controller state 4 of axis y1: d^2 w / d tau^2 in normalised time tau = w0 t, w0 = a0^(1/6) (x4&apos; = w0 x3; physical-time state = this / w0^4); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y1_5" valueReference="304" description="Controller state 5 of axis y1: d^1 w / d tau^1 in normalised time tau = w0 t, w0 = a0^(1/6) (x5&apos; = w0 x4; physical-time state = this / w0^5); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y1_6" valueReference="305" description="Controller state 6 of axis y1: d^0 w / d tau^0 in normalised time tau = w0 t, w0 = a0^(1/6) (x6&apos; = w0 x5; physical-time state = this / w0^6); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y4_1" valueReference="306" description="Controller state 1 of axis y4: d^5 w / d tau^5 in normalised time tau = w0 t, w0 = a0^(1/6) (x1&apos; = w0 (ks y - a~5 x1 - ... - a~0 x6); physical-time state = this / w0^1); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y4_2" valueReference="307" description="Controller state 2 of axis y4: d^4 w / d tau^4 in normalised time tau = w0 t, w0 = a0^(1/6) (x2&apos; = w0 x1; physical-time state = this / w0^2); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y4_3" valueReference="308" description="Controller state 3 of axis y4: d^3 w / d tau^3 in normalised time tau = w0 t, w0 = a0^(1/6) (x3&apos; = w0 x2; physical-time state = this / w0^3); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y4_4" valueReference="309" description="Controller state 4 of axis y4: d^2 w / d tau^2 in normalised time tau = w0 t, w0 = a0^(1/6) (x4&apos; = w0 x3; physical-time state = this / w0^4); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y4_5" valueReference="310" description="Controller state 5 of axis y4: d^1 w / d tau^1 in normalised time tau = w0 t, w0 = a0^(1/6) (x5&apos; = w0 x4; physical-time state = this / w0^5); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_y4_6" valueReference="311" description="Controller state 6 of axis y4: d^0 w / d tau^0 in normalised time tau = w0 t, w0 = a0^(1/6) (x6&apos; = w0 x5; physical-time state = this / w0^6); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z1_1" valueReference="312" description="Controller state 1 of axis z1: d^5 w / d tau^5 in normalised time tau = w0 t, w0 = a0^(1/6) (x1&apos; = w0 (ks y - a~5 x1 - ... - a~0 x6); physical-time state = this / w0^1); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z1_2" valueReference="313" description="Controller state 2 of axis z1: d^4 w / d tau^4 in normalised time tau = w0 t, w0 = a0^(1/6) (x2&apos; = w0 x1; physical-time state = this / w0^2); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z1_3" valueReference="314" description="Controller state 3 of axis z1: d^3 w / d tau^3 in normalised time tau = w0 t, w0 = a0^(1/6) (x3&apos; = w0 x2; physical-time state = this / w0^3); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z1_4" valueReference="315" description="Controller state 4 of axis z1: d^2 w / d tau^2 in normalised time tau = w0 t, w0 = a0^(1/6) (x4&apos; = w0 x3; physical-time state = this / w0^4); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z1_5" valueReference="316" description="Controller state 5 of axis z1: d^1 w / d tau^1 in normalised time tau = w0 t, w0 = a0^(1/6) (x5&apos; = w0 x4; physical-time state = this / w0^5); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z1_6" valueReference="317" description="Controller state 6 of axis z1: d^0 w / d tau^0 in normalised time tau = w0 t, w0 = a0^(1/6) (x6&apos; = w0 x5; physical-time state = this / w0^6); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z4_1" valueReference="318" description="Controller state 1 of axis z4: d^5 w / d tau^5 in normalised time tau = w0 t, w0 = a0^(1/6) (x1&apos; = w0 (ks y - a~5 x1 - ... - a~0 x6); physical-time state = this / w0^1); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z4_2" valueReference="319" description="Controller state 2 of axis z4: d^4 w / d tau^4 in normalised time tau = w0 t, w0 = a0^(1/6) (x2&apos; = w0 x1; physical-time state = this / w0^2); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z4_3" valueReference="320" description="Controller state 3 of axis z4: d^3 w / d tau^3 in normalised time tau = w0 t, w0 = a0^(1/6) (x3&apos; = w0 x2; physical-time state = this / w0^3); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z4_4" valueReference="321" description="Controller state 4 of axis z4: d^2 w / d tau^2 in normalised time tau = w0 t, w0 = a0^(1/6) (x4&apos; = w0 x3; physical-time state = this / w0^4); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z4_5" valueReference="322" description="Controller state 5 of axis z4: d^1 w / d tau^1 in normalised time tau = w0 t, w0 = a0^(1/6) (x5&apos; = w0 x4; physical-time state = this / w0^5); starts at 0" causality="output" variability="continuous" unit="V"/>
    <Float64 name="x_z4_6" valueReference="323" description="Controller state 6 of axis z4: d^0 w / d tau^0 in normalised time tau = w0 t, w0 = a0^(1/6) (x6&apos; = w0 x5; physical-time state = this / w0^6); starts at 0" causality="output" variability="continuous" unit="V"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="200" dependencies="110"/>
    <Output valueReference="201" dependencies="111"/>
    <Output valueReference="202" dependencies="112"/>
    <Output valueReference="203" dependencies="113"/>
    <Output valueReference="210" dependencies="110"/>
    <Output valueReference="211" dependencies="111"/>
    <Output valueReference="212" dependencies="112"/>
    <Output valueReference="213" dependencies="113"/>
    <Output valueReference="300" dependencies=""/>
    <Output valueReference="301" dependencies=""/>
    <Output valueReference="302" dependencies=""/>
    <Output valueReference="303" dependencies=""/>
    <Output valueReference="304" dependencies=""/>
    <Output valueReference="305" dependencies=""/>
    <Output valueReference="306" dependencies=""/>
    <Output valueReference="307" dependencies=""/>
    <Output valueReference="308" dependencies=""/>
    <Output valueReference="309" dependencies=""/>
    <Output valueReference="310" dependencies=""/>
    <Output valueReference="311" dependencies=""/>
    <Output valueReference="312" dependencies=""/>
    <Output valueReference="313" dependencies=""/>
    <Output valueReference="314" dependencies=""/>
    <Output valueReference="315" dependencies=""/>
    <Output valueReference="316" dependencies=""/>
    <Output valueReference="317" dependencies=""/>
    <Output valueReference="318" dependencies=""/>
    <Output valueReference="319" dependencies=""/>
    <Output valueReference="320" dependencies=""/>
    <Output valueReference="321" dependencies=""/>
    <Output valueReference="322" dependencies=""/>
    <Output valueReference="323" dependencies=""/>
    <InitialUnknown valueReference="200" dependencies="110"/>
    <InitialUnknown valueReference="201" dependencies="111"/>
    <InitialUnknown valueReference="202" dependencies="112"/>
    <InitialUnknown valueReference="203" dependencies="113"/>
    <InitialUnknown valueReference="210" dependencies="110"/>
    <InitialUnknown valueReference="211" dependencies="111"/>
    <InitialUnknown valueReference="212" dependencies="112"/>
    <InitialUnknown valueReference="213" dependencies="113"/>
    <InitialUnknown valueReference="300" dependencies=""/>
    <InitialUnknown valueReference="301" dependencies=""/>
    <InitialUnknown valueReference="302" dependencies=""/>
    <InitialUnknown valueReference="303" dependencies=""/>
    <InitialUnknown valueReference="304" dependencies=""/>
    <InitialUnknown valueReference="305" dependencies=""/>
    <InitialUnknown valueReference="306" dependencies=""/>
    <InitialUnknown valueReference="307" dependencies=""/>
    <InitialUnknown valueReference="308" dependencies=""/>
    <InitialUnknown valueReference="309" dependencies=""/>
    <InitialUnknown valueReference="310" dependencies=""/>
    <InitialUnknown valueReference="311" dependencies=""/>
    <InitialUnknown valueReference="312" dependencies=""/>
    <InitialUnknown valueReference="313" dependencies=""/>
    <InitialUnknown valueReference="314" dependencies=""/>
    <InitialUnknown valueReference="315" dependencies=""/>
    <InitialUnknown valueReference="316" dependencies=""/>
    <InitialUnknown valueReference="317" dependencies=""/>
    <InitialUnknown valueReference="318" dependencies=""/>
    <InitialUnknown valueReference="319" dependencies=""/>
    <InitialUnknown valueReference="320" dependencies=""/>
    <InitialUnknown valueReference="321" dependencies=""/>
    <InitialUnknown valueReference="322" dependencies=""/>
    <InitialUnknown valueReference="323" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
