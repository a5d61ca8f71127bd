<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="RotorAmb" guid="{ab296ea7-4f71-e8ad-0022-3a96adc6104a}" description="Flexible rotor with four discs on two active magnetic bearings (Timoshenko FE, optional shaft damage, unbalance, white-noise forces): coil currents [A] in, disc and bearing-sensor displacements [m], velocities [m/s], speed out; exact step" generationTool="fmi-export 0.1.0" version="0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="RotorAmb" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="N.m2/A2">
      <BaseUnit kg="1" m="3" s="-2" A="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/A">
      <BaseUnit kg="1" m="1" s="-2" A="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N2.s">
      <BaseUnit kg="2" m="2" s="-3"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m">
      <BaseUnit kg="1" m="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m2.s">
      <BaseUnit m="2" s="1"/>
    </Unit>
    <Unit name="m2/s">
      <BaseUnit m="2" s="-1"/>
    </Unit>
    <Unit name="m4">
      <BaseUnit m="4"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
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
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.0001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="shaft_length_m" valueReference="1" description="Shaft length from x = 0 (left end, at or left of d1)" causality="parameter" variability="fixed">
      <Real unit="m" start="0.45" min="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="shaft_youngs_modulus_pa" valueReference="2" description="Young&apos;s modulus E of the shaft (steel)" causality="parameter" variability="fixed">
      <Real unit="Pa" start="2.1e11" min="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="shaft_poisson_ratio" valueReference="3" description="Poisson ratio nu of the shaft, in (-1, 0.5]; G = E / (2 (1 + nu))" causality="parameter" variability="fixed">
      <Real start="0.3" min="-1"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="shaft_density_kg_m3" valueReference="4" description="Density of the shaft" causality="parameter" variability="fixed">
      <Real unit="kg/m3" start="7850" min="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="shaft_shear_coefficient" valueReference="5" description="Timoshenko shear coefficient kappa; 0: Cowper&apos;s formula for the section" causality="parameter" variability="fixed">
      <Real start="0" min="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="shaft_outer_diameter_m" valueReference="6" description="Outer diameter of the hollow circular shaft section (6 mm: A_s, I_s of Table 1); 0: use shaft_area_m2 and shaft_second_moment_m4" causality="parameter" variability="fixed">
      <Real unit="m" start="0.006" min="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="shaft_inner_diameter_m" valueReference="7" description="Inner diameter of the hollow circular shaft section (0: solid)" causality="parameter" variability="fixed">
      <Real unit="m" start="0.004" min="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="shaft_area_m2" valueReference="8" description="Section area A_s (Table 1: 1.57e-5), used with shaft_second_moment_m4 when shaft_outer_diameter_m = 0; 0: unused" causality="parameter" variability="fixed">
      <Real unit="m2" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="shaft_second_moment_m4" valueReference="9" description="Second moment of area I_s (Table 1: 5.10e-11), used with shaft_area_m2; 0: unused" causality="parameter" variability="fixed">
      <Real unit="m4" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="shaft_elements_s1" valueReference="10" description="Finite elements in segment s1 (d1-d2), a damage zone counting as one (a fault near a disc needs 3); [1, 3, 1] is the paper&apos;s 6-node mesh" causality="parameter" variability="fixed">
      <Integer start="1" min="1" max="1000"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="shaft_elements_s2" valueReference="11" description="Finite elements in segment s2 (d2-d3), a damage zone counting as one (a fault near a disc needs 3); [1, 3, 1] is the paper&apos;s 6-node mesh" causality="parameter" variability="fixed">
      <Integer start="3" min="1" max="1000"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="shaft_elements_s3" valueReference="12" description="Finite elements in segment s3 (d3-d4), a damage zone counting as one (a fault near a disc needs 3); [1, 3, 1] is the paper&apos;s 6-node mesh" causality="parameter" variability="fixed">
      <Integer start="1" min="1" max="1000"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="shaft_elements_per_overhang" valueReference="13" description="Finite elements in each overhang (shaft end to d1, d4 to shaft end), if any" causality="parameter" variability="fixed">
      <Integer start="1" min="1" max="1000"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="d1_position_m" valueReference="14" description="Axial position of disc d1 (increasing from d1 to d4)" causality="parameter" variability="fixed">
      <Real unit="m" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="d1_mass_kg" valueReference="15" description="Mass md of disc d1, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg" start="0.088" min="0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="d1_diametral_inertia_kg_m2" valueReference="16" description="Diametral moment of inertia Id of disc d1, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="3.1e-5" min="0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="d1_polar_inertia_kg_m2" valueReference="17" description="Polar moment of inertia Ip of disc d1, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="6.02e-5" min="0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="d2_position_m" valueReference="18" description="Axial position of disc d2 (increasing from d1 to d4)" causality="parameter" variability="fixed">
      <Real unit="m" start="0.15" min="0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="d2_mass_kg" valueReference="19" description="Mass md of disc d2, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg" start="0.088" min="0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="d2_diametral_inertia_kg_m2" valueReference="20" description="Diametral moment of inertia Id of disc d2, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="3.1e-5" min="0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="d2_polar_inertia_kg_m2" valueReference="21" description="Polar moment of inertia Ip of disc d2, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="6.02e-5" min="0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="d3_position_m" valueReference="22" description="Axial position of disc d3 (increasing from d1 to d4)" causality="parameter" variability="fixed">
      <Real unit="m" start="0.3" min="0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="d3_mass_kg" valueReference="23" description="Mass md of disc d3, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg" start="0.088" min="0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="d3_diametral_inertia_kg_m2" valueReference="24" description="Diametral moment of inertia Id of disc d3, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="3.1e-5" min="0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="d3_polar_inertia_kg_m2" valueReference="25" description="Polar moment of inertia Ip of disc d3, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="6.02e-5" min="0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="d4_position_m" valueReference="26" description="Axial position of disc d4 (increasing from d1 to d4)" causality="parameter" variability="fixed">
      <Real unit="m" start="0.45" min="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="d4_mass_kg" valueReference="27" description="Mass md of disc d4, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg" start="0.088" min="0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="d4_diametral_inertia_kg_m2" valueReference="28" description="Diametral moment of inertia Id of disc d4, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="3.1e-5" min="0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="d4_polar_inertia_kg_m2" valueReference="29" description="Polar moment of inertia Ip of disc d4, Table 1" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="6.02e-5" min="0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="damping_disc_viscous_n_s_m" valueReference="30" description="Air-resistance damping at each disc&apos;s y and z (not in the paper)" causality="parameter" variability="fixed">
      <Real unit="N.s/m" start="0.5" min="0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="damping_stiffness_proportional_s" valueReference="31" description="Stiffness-proportional damping beta, C += beta K (not in the paper)" causality="parameter" variability="fixed">
      <Real unit="s" start="2e-5" min="0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="fault_segment" valueReference="32" description="Faulted shaft segment: 0 healthy, 1 s1 (d1-d2), 2 s2 (d2-d3), 3 s3 (d3-d4); with fault_position = 0 any non-zero value enables the fault" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="3"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="fault_position" valueReference="33" description="Damage zone inside its segment: 1 near-left, 2 centre, 3 near-right; 0: placed by fault_start_m" causality="parameter" variability="fixed">
      <Integer start="2" min="0" max="3"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="fault_start_m" valueReference="34" description="Axial start of the damage zone when fault_position = 0" causality="parameter" variability="fixed">
      <Real unit="m" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="fault_length_m" valueReference="35" description="Damage length L_d, Eq. (13)-(14) (paper: 0.02 m)" causality="parameter" variability="fixed">
      <Real unit="m" start="0.02" min="0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="fault_xi_s" valueReference="36" description="Factor xi_s in (0, 1] of the shear area of the damaged element, Eq. (13)-(14) (1: healthy)" causality="parameter" variability="fixed">
      <Real start="0.7" min="0" max="1"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="fault_xi_b" valueReference="37" description="Factor xi_b in (0, 1] of the second moment of the damaged element, Eq. (13)-(14) (1: healthy)" causality="parameter" variability="fixed">
      <Real start="0.7" min="0" max="1"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="amb_force_constant_n_m2_a2" valueReference="38" description="AMB constant Km of Eq. (1)-(2): 4 Km ib / g^2 = 8 N/A (Table 2)" causality="parameter" variability="fixed">
      <Real unit="N.m2/A2" start="6.514657980456026e-6" min="0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="amb_bias_current_a" valueReference="39" description="AMB bias current ib, Table 2" causality="parameter" variability="fixed">
      <Real unit="A" start="0.307" min="0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="amb_air_gap_m" valueReference="40" description="AMB air gap g, Table 2" causality="parameter" variability="fixed">
      <Real unit="m" start="0.001" min="0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="speed_rad_s" valueReference="41" description="Constant spin speed Omega, Table 1" causality="parameter" variability="fixed">
      <Real unit="rad/s" start="315" min="0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="d1_mass_eccentricity_kg_m" valueReference="42" description="Unbalance of disc d1: mass times eccentricity" causality="parameter" variability="fixed">
      <Real unit="kg.m" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="d1_unbalance_phase_rad" valueReference="43" description="Angular position of the unbalance of disc d1 at t = 0" causality="parameter" variability="fixed">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="d2_mass_eccentricity_kg_m" valueReference="44" description="Unbalance of disc d2: mass times eccentricity" causality="parameter" variability="fixed">
      <Real unit="kg.m" start="1e-7" min="0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="d2_unbalance_phase_rad" valueReference="45" description="Angular position of the unbalance of disc d2 at t = 0" causality="parameter" variability="fixed">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="d3_mass_eccentricity_kg_m" valueReference="46" description="Unbalance of disc d3: mass times eccentricity" causality="parameter" variability="fixed">
      <Real unit="kg.m" start="1e-7" min="0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="d3_unbalance_phase_rad" valueReference="47" description="Angular position of the unbalance of disc d3 at t = 0" causality="parameter" variability="fixed">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="d4_mass_eccentricity_kg_m" valueReference="48" description="Unbalance of disc d4: mass times eccentricity" causality="parameter" variability="fixed">
      <Real unit="kg.m" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="d4_unbalance_phase_rad" valueReference="49" description="Angular position of the unbalance of disc d4 at t = 0" causality="parameter" variability="fixed">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="noise_intensity_n2_s" valueReference="50" description="Two-sided intensity W of the white-noise forces at y, z of each disc: E[w(t) w(s)] = W delta(t - s)" causality="parameter" variability="fixed">
      <Real unit="N2.s" start="1e-5" min="0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="noise_seed" valueReference="51" description="Seed of the noise generator; its state is part of the FMU state" causality="parameter" variability="fixed">
      <Integer start="1" min="0" max="2147483647"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="sensor_noise_m2_s" valueReference="52" description="Two-sided intensity of the bearing-sensor noise; 0: none" causality="parameter" variability="fixed">
      <Real unit="m2.s" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="plant_model" valueReference="53" description="Mechanical model: 0 the finite-element model, Eq. (9)-(12); 1 the reduced 4-disc model of Fig. 4, Eq. (17)-(19)" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="amb_fault_axis" valueReference="54" description="Bearing axis with a faulty actuator or probe: 0 none, 1 y1, 2 y4, 3 z1, 4 z4" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="4"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="amb_fault_force_factor" valueReference="55" description="Actuator force per control current of the faulty axis relative to km_i, Eq. (3) (1: healthy; 0.9: a 10 % loss)" causality="parameter" variability="fixed">
      <Real start="1" min="0" max="10"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="amb_fault_sensor_gain" valueReference="56" description="Probe gain of the faulty axis relative to nominal: its bearing output is gain x displacement + offset (1: healthy)" causality="parameter" variability="fixed">
      <Real start="1" min="0" max="10"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="amb_fault_sensor_offset_m" valueReference="57" description="Probe zero error of the faulty axis: what it reads with the rotor centred (0: healthy)" causality="parameter" variability="fixed">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="disc_noise_m2_s" valueReference="58" description="Two-sided intensity of white measurement noise on each disc displacement output d*_y, d*_z (a sample held over a step h has variance intensity / h; not seen by the controller); 0: none" causality="parameter" variability="fixed">
      <Real unit="m2.s" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="disc_velocity_noise_m2_per_s" valueReference="59" description="Two-sided intensity of white measurement noise on each disc velocity output d*_vy, d*_vz (variance intensity / h per step); 0: none" causality="parameter" variability="fixed">
      <Real unit="m2/s" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="current_y1" valueReference="100" description="Control current of the y1 bearing coil (held constant over each step), Eq. (3)" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="current_y4" valueReference="101" description="Control current of the y4 bearing coil (held constant over each step), Eq. (3)" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="current_z1" valueReference="102" description="Control current of the z1 bearing coil (held constant over each step), Eq. (3)" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="current_z4" valueReference="103" description="Control current of the z4 bearing coil (held constant over each step), Eq. (3)" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="d1_y" valueReference="200" description="Displacement y of disc d1, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="d1_z" valueReference="201" description="Displacement z of disc d1, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="d1_vy" valueReference="202" description="Velocity dy/dt of disc d1, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="d1_vz" valueReference="203" description="Velocity dz/dt of disc d1, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="d2_y" valueReference="204" description="Displacement y of disc d2, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="d2_z" valueReference="205" description="Displacement z of disc d2, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="d2_vy" valueReference="206" description="Velocity dy/dt of disc d2, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="d2_vz" valueReference="207" description="Velocity dz/dt of disc d2, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="d3_y" valueReference="208" description="Displacement y of disc d3, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="d3_z" valueReference="209" description="Displacement z of disc d3, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="d3_vy" valueReference="210" description="Velocity dy/dt of disc d3, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="d3_vz" valueReference="211" description="Velocity dz/dt of disc d3, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="d4_y" valueReference="212" description="Displacement y of disc d4, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="d4_z" valueReference="213" description="Displacement z of disc d4, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="d4_vy" valueReference="214" description="Velocity dy/dt of disc d4, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="d4_vz" valueReference="215" description="Velocity dz/dt of disc d4, plus its measurement noise (disc_noise_m2_s, disc_velocity_noise_m2_per_s; default none)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="bearing_y1" valueReference="220" description="Bearing-sensor displacement y1: y of disc d1 plus sensor noise" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="bearing_y4" valueReference="221" description="Bearing-sensor displacement y4: y of disc d4 plus sensor noise" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="bearing_z1" valueReference="222" description="Bearing-sensor displacement z1: z of disc d1 plus sensor noise" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="bearing_z4" valueReference="223" description="Bearing-sensor displacement z4: z of disc d4 plus sensor noise" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="shaft_speed" valueReference="230" description="Shaft spin speed (constant: speed_rad_s)" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="amb_km_z_n_m" valueReference="240" description="Displacement stiffness km_z = 4 Km ib^2 / g^3 of each bearing axis, Eq. (2); the rotor sees -km_z" causality="calculatedParameter" variability="fixed">
      <Real unit="N/m"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="amb_km_i_n_a" valueReference="241" description="Current stiffness km_i = 4 Km ib / g^2 of each bearing axis, Eq. (2): f = km_z x - km_i i" causality="calculatedParameter" variability="fixed">
      <Real unit="N/A"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
      <Unknown index="85" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86" dependencies="39 40 41"/>
      <Unknown index="87" dependencies="39 40 41"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
