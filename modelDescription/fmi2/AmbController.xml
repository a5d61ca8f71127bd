<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AmbController" guid="{8cdfed07-fdf2-cd4e-38a1-8527af78c657}" description="Four-axis 6th-order AMB controller (axes y1, y4, z1, z4): bearing displacements [m] in, coil control currents [A] and the 24 controller states out; exact zero-order-hold step" generationTool="fmi-export 0.1.0" version="0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AmbController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="a0" valueReference="1" description="Denominator coefficient a0 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed">
      <Real unit="1/s6" start="6.027620186650283e18"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="a1" valueReference="2" description="Denominator coefficient a1 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed">
      <Real unit="1/s5" start="1.2062355229108042e19"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="a2" valueReference="3" description="Denominator coefficient a2 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed">
      <Real unit="1/s4" start="1.4231744593481874e16"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="a3" valueReference="4" description="Denominator coefficient a3 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed">
      <Real unit="1/s3" start="4.066220244989769e12"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="a4" valueReference="5" description="Denominator coefficient a4 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed">
      <Real unit="1/s2" start="5.2637545853419805e8"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="a5" valueReference="6" description="Denominator coefficient a5 of G(s) = (c5 s^5 + ... + c0)/(s^6 + a5 s^5 + ... + a0), Eq. (4); all four axes; G must be stable" causality="parameter" variability="fixed">
      <Real unit="1/s" start="37359.78947446201"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="c0" valueReference="7" description="Numerator coefficient c0 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed">
      <Real unit="1/s6" start="-1.0849716335970509e19"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="c1" valueReference="8" description="Numerator coefficient c1 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed">
      <Real unit="1/s5" start="-2.524970096187803e18"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="c2" valueReference="9" description="Numerator coefficient c2 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed">
      <Real unit="1/s4" start="-2.537025336561104e16"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="c3" valueReference="10" description="Numerator coefficient c3 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed">
      <Real unit="1/s3" start="-1.2055240373300566e13"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="c4" valueReference="11" description="Numerator coefficient c4 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed">
      <Real unit="1/s2" start="0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="c5" valueReference="12" description="Numerator coefficient c5 of G(s), Eq. (4); all four axes" causality="parameter" variability="fixed">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="sensor_gain_v_m" valueReference="13" description="Sensor gain ks (in B of Eq. 8), Table 2; all four axes; non-zero" causality="parameter" variability="fixed">
      <Real unit="V/m" start="19000"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="amplifier_gain_a_v" valueReference="14" description="Power amplifier gain kp: control current = kp * controller voltage, Table 2; all four axes" causality="parameter" variability="fixed">
      <Real unit="A/V" start="-0.25"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="excitation_kind" valueReference="15" description="Built-in test-signal generator (ISO 14839-3 excitation): 0 off, 1 multisine (random phases), 2 logarithmic sweep, 3 PRBS; periodic in excitation_period_s" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="3"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="excitation_axis" valueReference="16" description="Axis the generator drives: 0 y1, 1 y4, 2 z1, 3 z4 (when excitation_axes is 0)" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="3"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="excitation_axes" valueReference="24" description="Several axes at once (multisine only): sum of 1 y1, 2 y4, 4 z1, 8 z4; the lines are dealt to them in turn from the lowest, so each line is excited on one axis, each axis&apos; signal at excitation_amplitude_a peak; 0: excitation_axis alone [1]" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="15"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="excitation_lines" valueReference="17" description="Multisine: at most this many lines, harmonics of 1/excitation_period_s in the band (log-spaced when the band holds more) [1]" causality="parameter" variability="fixed">
      <Integer start="200" min="1"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="excitation_seed" valueReference="18" description="Seed of the multisine phases and of the PRBS start state [1]" causality="parameter" variability="fixed">
      <Integer start="1" min="0" max="2147483647"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="excitation_amplitude_a" valueReference="19" description="Peak of the generated test current; at most current_limit_a" causality="parameter" variability="fixed">
      <Real unit="A" start="0.02"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="excitation_f_min_hz" valueReference="20" description="Lower edge of the excited band (sweep start)" causality="parameter" variability="fixed">
      <Real unit="Hz" start="5"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="excitation_f_max_hz" valueReference="21" description="Upper edge of the excited band (sweep end; PRBS clock &gt;= 2.5 times it)" causality="parameter" variability="fixed">
      <Real unit="Hz" start="2000"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="excitation_period_s" valueReference="22" description="Period of the test signal: lines on multiples of 1/period; a whole number of communication steps for leakage-free averaging" causality="parameter" variability="fixed">
      <Real unit="s" start="1"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="current_limit_a" valueReference="23" description="Largest test-current peak accepted: the bias current ib (Table 2), beyond which one magnet&apos;s coil current would turn negative" causality="parameter" variability="fixed">
      <Real unit="A" start="0.307"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="bearing_y1" valueReference="100" description="Measured rotor displacement at the y1 bearing sensor (held constant over each step)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="bearing_y4" valueReference="101" description="Measured rotor displacement at the y4 bearing sensor (held constant over each step)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="bearing_z1" valueReference="102" description="Measured rotor displacement at the z1 bearing sensor (held constant over each step)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="bearing_z4" valueReference="103" description="Measured rotor displacement at the z4 bearing sensor (held constant over each step)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="excitation_y1" valueReference="110" description="External test current added to the y1 control current (ISO 14839-3 injection point: controller output); passes straight to current_y1" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="excitation_y4" valueReference="111" description="External test current added to the y4 control current (ISO 14839-3 injection point: controller output); passes straight to current_y4" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="excitation_z1" valueReference="112" description="External test current added to the z1 control current (ISO 14839-3 injection point: controller output); passes straight to current_z1" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="excitation_z4" valueReference="113" description="External test current added to the z4 control current (ISO 14839-3 injection point: controller output); passes straight to current_z4" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="current_y1" valueReference="200" description="Control current of the y1 bearing coil, kp (c~5 x1 + ... + c~0 x6) from the state at the end of the step, plus injected_y1" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="current_y4" valueReference="201" description="Control current of the y4 bearing coil, kp (c~5 x1 + ... + c~0 x6) from the state at the end of the step, plus injected_y4" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="current_z1" valueReference="202" description="Control current of the z1 bearing coil, kp (c~5 x1 + ... + c~0 x6) from the state at the end of the step, plus injected_z1" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="current_z4" valueReference="203" description="Control current of the z4 bearing coil, kp (c~5 x1 + ... + c~0 x6) from the state at the end of the step, plus injected_z4" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="injected_y1" valueReference="210" description="Test current injected on the y1 axis: excitation_y1 plus the built-in generator at the current time (0 when off); current_y1 / injected_y1 is the sensitivity function" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="injected_y4" valueReference="211" description="Test current injected on the y4 axis: excitation_y4 plus the built-in generator at the current time (0 when off); current_y4 / injected_y4 is the sensitivity function" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="injected_z1" valueReference="212" description="Test current injected on the z1 axis: excitation_z1 plus the built-in generator at the current time (0 when off); current_z1 / injected_z1 is the sensitivity function" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="injected_z4" valueReference="213" description="Test current injected on the z4 axis: excitation_z4 plus the built-in generator at the current time (0 when off); current_z4 / injected_z4 is the sensitivity function" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="x_y1_1" valueReference="300" description="Controller state 1 of axis y1: d^5 w / d tau^5 in normalised time tau = w0 t, w0 = a0^(1/6) (x1&apos; = w0 (ks y - a~5 x1 - ... - a~0 x6); physical-time state = this / w0^1); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="x_y1_2" valueReference="301" description="Controller state 2 of axis y1: d^4 w / d tau^4 in normalised time tau = w0 t, w0 = a0^(1/6) (x2&apos; = w0 x1; physical-time state = this / w0^2); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="x_y1_3" valueReference="302" description="Controller state 3 of axis y1: d^3 w / d tau^3 in normalised time tau = w0 t, w0 = a0^(1/6) (x3&apos; = w0 x2; physical-time state = this / w0^3); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="x_y1_4" valueReference="303" description="Controller state 4 of axis y1: d^2 w / d tau^2 in normalised time tau = w0 t, w0 = a0^(1/6) (x4&apos; = w0 x3; physical-time state = this / w0^4); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="x_y1_5" valueReference="304" description="Controller state 5 of axis y1: d^1 w / d tau^1 in normalised time tau = w0 t, w0 = a0^(1/6) (x5&apos; = w0 x4; physical-time state = this / w0^5); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="x_y1_6" valueReference="305" description="Controller state 6 of axis y1: d^0 w / d tau^0 in normalised time tau = w0 t, w0 = a0^(1/6) (x6&apos; = w0 x5; physical-time state = this / w0^6); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="x_y4_1" valueReference="306" description="Controller state 1 of axis y4: d^5 w / d tau^5 in normalised time tau = w0 t, w0 = a0^(1/6) (x1&apos; = w0 (ks y - a~5 x1 - ... - a~0 x6); physical-time state = this / w0^1); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="x_y4_2" valueReference="307" description="Controller state 2 of axis y4: d^4 w / d tau^4 in normalised time tau = w0 t, w0 = a0^(1/6) (x2&apos; = w0 x1; physical-time state = this / w0^2); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="x_y4_3" valueReference="308" description="Controller state 3 of axis y4: d^3 w / d tau^3 in normalised time tau = w0 t, w0 = a0^(1/6) (x3&apos; = w0 x2; physical-time state = this / w0^3); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="x_y4_4" valueReference="309" description="Controller state 4 of axis y4: d^2 w / d tau^2 in normalised time tau = w0 t, w0 = a0^(1/6) (x4&apos; = w0 x3; physical-time state = this / w0^4); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="x_y4_5" valueReference="310" description="Controller state 5 of axis y4: d^1 w / d tau^1 in normalised time tau = w0 t, w0 = a0^(1/6) (x5&apos; = w0 x4; physical-time state = this / w0^5); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="x_y4_6" valueReference="311" description="Controller state 6 of axis y4: d^0 w / d tau^0 in normalised time tau = w0 t, w0 = a0^(1/6) (x6&apos; = w0 x5; physical-time state = this / w0^6); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="x_z1_1" valueReference="312" description="Controller state 1 of axis z1: d^5 w / d tau^5 in normalised time tau = w0 t, w0 = a0^(1/6) (x1&apos; = w0 (ks y - a~5 x1 - ... - a~0 x6); physical-time state = this / w0^1); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="x_z1_2" valueReference="313" description="Controller state 2 of axis z1: d^4 w / d tau^4 in normalised time tau = w0 t, w0 = a0^(1/6) (x2&apos; = w0 x1; physical-time state = this / w0^2); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="x_z1_3" valueReference="314" description="Controller state 3 of axis z1: d^3 w / d tau^3 in normalised time tau = w0 t, w0 = a0^(1/6) (x3&apos; = w0 x2; physical-time state = this / w0^3); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="x_z1_4" valueReference="315" description="Controller state 4 of axis z1: d^2 w / d tau^2 in normalised time tau = w0 t, w0 = a0^(1/6) (x4&apos; = w0 x3; physical-time state = this / w0^4); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="x_z1_5" valueReference="316" description="Controller state 5 of axis z1: d^1 w / d tau^1 in normalised time tau = w0 t, w0 = a0^(1/6) (x5&apos; = w0 x4; physical-time state = this / w0^5); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="x_z1_6" valueReference="317" description="Controller state 6 of axis z1: d^0 w / d tau^0 in normalised time tau = w0 t, w0 = a0^(1/6) (x6&apos; = w0 x5; physical-time state = this / w0^6); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="x_z4_1" valueReference="318" description="Controller state 1 of axis z4: d^5 w / d tau^5 in normalised time tau = w0 t, w0 = a0^(1/6) (x1&apos; = w0 (ks y - a~5 x1 - ... - a~0 x6); physical-time state = this / w0^1); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="x_z4_2" valueReference="319" description="Controller state 2 of axis z4: d^4 w / d tau^4 in normalised time tau = w0 t, w0 = a0^(1/6) (x2&apos; = w0 x1; physical-time state = this / w0^2); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="x_z4_3" valueReference="320" description="Controller state 3 of axis z4: d^3 w / d tau^3 in normalised time tau = w0 t, w0 = a0^(1/6) (x3&apos; = w0 x2; physical-time state = this / w0^3); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="x_z4_4" valueReference="321" description="Controller state 4 of axis z4: d^2 w / d tau^2 in normalised time tau = w0 t, w0 = a0^(1/6) (x4&apos; = w0 x3; physical-time state = this / w0^4); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="x_z4_5" valueReference="322" description="Controller state 5 of axis z4: d^1 w / d tau^1 in normalised time tau = w0 t, w0 = a0^(1/6) (x5&apos; = w0 x4; physical-time state = this / w0^5); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="x_z4_6" valueReference="323" description="Controller state 6 of axis z4: d^0 w / d tau^0 in normalised time tau = w0 t, w0 = a0^(1/6) (x6&apos; = w0 x5; physical-time state = this / w0^6); starts at 0" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="34" dependencies="30"/>
      <Unknown index="35" dependencies="31"/>
      <Unknown index="36" dependencies="32"/>
      <Unknown index="37" dependencies="33"/>
      <Unknown index="38" dependencies="30"/>
      <Unknown index="39" dependencies="31"/>
      <Unknown index="40" dependencies="32"/>
      <Unknown index="41" dependencies="33"/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="34" dependencies="30"/>
      <Unknown index="35" dependencies="31"/>
      <Unknown index="36" dependencies="32"/>
      <Unknown index="37" dependencies="33"/>
      <Unknown index="38" dependencies="30"/>
      <Unknown index="39" dependencies="31"/>
      <Unknown index="40" dependencies="32"/>
      <Unknown index="41" dependencies="33"/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
