<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="QuadrotorPlant" guid="{f1322227-5520-4388-95b7-09a54a359beb}" description="Rigid-body quadrotor with variable payload (eq. 1-2 of the LR-SMC paper, Table 1 drag), vertical disturbance, optional motor lag and ground contact; Co-Simulation: classical RK4 at a fixed internal step, split exactly at payload events; Model Exchange: the same equations for the importer&apos;s integrator, payload events as time events, the ground as state events" author="Hoverload" version="0.1.0" generationTool="Hoverload fmu-build 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="2">
  <ModelExchange modelIdentifier="QuadrotorPlant" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="QuadrotorPlant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.m.s">
      <BaseUnit kg="1" m="2" s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="N/s">
      <BaseUnit kg="1" m="1" s="-3"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Life-cycle and step events (instantiation, mode changes, resets, state restores)"/>
    <Category name="logStatusWarning" description="Messages of calls that returned fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that returned fmi2Discard (refused values, failed steps)"/>
    <Category name="logStatusError" description="Messages of calls that returned fmi2Error"/>
    <Category name="logStatusFatal" description="Messages of calls that returned fmi2Fatal"/>
    <Category name="logAll" description="All of the categories above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="thrust" valueReference="0" description="Commanded total thrust of the four rotors, along the body z axis (limited to [0, thrust_max]; held over the step)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_x" valueReference="1" description="Body torque about the x (roll) axis, held over the step" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_y" valueReference="2" description="Body torque about the y (pitch) axis, held over the step" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_z" valueReference="3" description="Body torque about the z (yaw) axis, held over the step" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="d_ext" valueReference="4" description="Extra vertical force added to d(t), for masters that inject their own disturbance; held over the step" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="5" description="Position x (earth frame) at the end of the last step" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="6" description="Position y (earth frame) at the end of the last step" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="7" description="Altitude z (earth frame, up positive) at the end of the last step" causality="output" variability="continuous">
      <Real unit="m" reinit="true"/>
    </ScalarVariable>
    <ScalarVariable name="vx" valueReference="8" description="Velocity x at the end of the last step" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="vy" valueReference="9" description="Velocity y at the end of the last step" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="vz" valueReference="10" description="Vertical velocity at the end of the last step" causality="output" variability="continuous">
      <Real unit="m/s" reinit="true"/>
    </ScalarVariable>
    <ScalarVariable name="az" valueReference="11" description="Vertical acceleration at the end of the last step with the held inputs (0 while resting on the ground)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="12" description="Roll angle at the end of the last step" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="13" description="Pitch angle at the end of the last step" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="psi" valueReference="14" description="Yaw angle at the end of the last step" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="omega_x" valueReference="15" description="Roll rate phi&apos; (Euler angle rate, eq. 2) at the end of the last step" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="omega_y" valueReference="16" description="Pitch rate theta&apos; (Euler angle rate, eq. 2) at the end of the last step" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="omega_z" valueReference="17" description="Yaw rate psi&apos; (Euler angle rate, eq. 2) at the end of the last step" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="mass" valueReference="18" description="Total mass m(t) at the end of the last step (m_start plus the payload events so far)" causality="output" variability="continuous">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="d" valueReference="19" description="Vertical disturbance now acting: d_bias + d_amplitude*sin(d_omega*t + d_phase) + d_ext at the end of the last step" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="m_start" valueReference="20" description="Mass at the start, before any payload event (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1e-6" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="l" valueReference="21" description="Arm length (Table 1); documentation and torque mixing only: the inputs are torques, so l does not enter the equations" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="Ixx" valueReference="22" description="Moment of inertia about the body x axis (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-9" start="1.25"/>
    </ScalarVariable>
    <ScalarVariable name="Iyy" valueReference="23" description="Moment of inertia about the body y axis (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-9" start="1.25"/>
    </ScalarVariable>
    <ScalarVariable name="Izz" valueReference="24" description="Moment of inertia about the body z axis (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-9" start="2.5"/>
    </ScalarVariable>
    <ScalarVariable name="kd_x" valueReference="25" description="Linear drag coefficient on vx (Table 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.s/m" min="0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="kd_y" valueReference="26" description="Linear drag coefficient on vy (Table 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.s/m" min="0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="kd_z" valueReference="27" description="Linear drag coefficient on vz (Table 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.s/m" min="0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="kd_phi" valueReference="28" description="Rotational drag coefficient on the roll rate (Table 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s" min="0" start="0.012"/>
    </ScalarVariable>
    <ScalarVariable name="kd_theta" valueReference="29" description="Rotational drag coefficient on the pitch rate (Table 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s" min="0" start="0.012"/>
    </ScalarVariable>
    <ScalarVariable name="kd_psi" valueReference="30" description="Rotational drag coefficient on the yaw rate (Table 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s" min="0" start="0.012"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="31" description="Gravitational acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0" max="100" start="9.8"/>
    </ScalarVariable>
    <ScalarVariable name="z_start" valueReference="32" description="Initial altitude (&gt;= 0 when ground is true)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="vz_start" valueReference="33" description="Initial vertical velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="phi_start" valueReference="34" description="Initial roll angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_start" valueReference="35" description="Initial pitch angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="psi_start" valueReference="36" description="Initial yaw angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load_time_1" valueReference="37" description="Time of payload event 1: the mass changes by load_delta_1 exactly at this time (no effect while load_delta_1 = 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load_delta_1" valueReference="38" description="Mass change of payload event 1 (positive: load picked up, negative: released; 0: no event)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load_time_2" valueReference="39" description="Time of payload event 2: the mass changes by load_delta_2 exactly at this time (no effect while load_delta_2 = 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load_delta_2" valueReference="40" description="Mass change of payload event 2 (positive: load picked up, negative: released; 0: no event)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load_time_3" valueReference="41" description="Time of payload event 3: the mass changes by load_delta_3 exactly at this time (no effect while load_delta_3 = 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load_delta_3" valueReference="42" description="Mass change of payload event 3 (positive: load picked up, negative: released; 0: no event)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load_time_4" valueReference="43" description="Time of payload event 4: the mass changes by load_delta_4 exactly at this time (no effect while load_delta_4 = 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load_delta_4" valueReference="44" description="Mass change of payload event 4 (positive: load picked up, negative: released; 0: no event)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="d_bias" valueReference="45" description="Constant part of the vertical disturbance d(t)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N" min="-1e7" max="1e7" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="d_amplitude" valueReference="46" description="Amplitude of the sinusoidal part of d(t) = d_bias + d_amplitude*sin(d_omega*t + d_phase)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N" min="-1e7" max="1e7" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="d_omega" valueReference="47" description="Angular frequency of the sinusoidal part of d(t)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="d_phase" valueReference="48" description="Phase of the sinusoidal part of d(t) at t = 0" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="thrust_max" valueReference="49" description="Upper thrust limit (the lower limit is 0; default: effectively none)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N" min="0" start="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="motor_tau" valueReference="50" description="Time constant of the first-order motor lag between the commanded and the actual thrust (0: no lag)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ground" valueReference="51" description="True: the vehicle rests on z = 0 while the thrust cannot lift it and never falls through the ground" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="internal_step" valueReference="52" description="Longest RK4 sub-step: a communication step is split at payload events and each part into equal sub-steps no longer than this" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" max="1" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="thrust_actual" valueReference="53" description="Thrust the rotors produce: the motor lag state (with motor_tau = 0 it is not lagged and equals the clamped command at the last step; as a Model Exchange state it then has derivative 0 and is unused)" causality="local" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="54" description="Derivative of x: vx" causality="local" variability="continuous">
      <Real unit="m/s" derivative="6"/>
    </ScalarVariable>
    <ScalarVariable name="der(y)" valueReference="55" description="Derivative of y: vy" causality="local" variability="continuous">
      <Real unit="m/s" derivative="7"/>
    </ScalarVariable>
    <ScalarVariable name="der(z)" valueReference="56" description="Derivative of z: vz (0 while resting on the ground)" causality="local" variability="continuous">
      <Real unit="m/s" derivative="8"/>
    </ScalarVariable>
    <ScalarVariable name="der(vx)" valueReference="57" description="Derivative of vx: horizontal acceleration x" causality="local" variability="continuous">
      <Real unit="m/s2" derivative="9"/>
    </ScalarVariable>
    <ScalarVariable name="der(vy)" valueReference="58" description="Derivative of vy: horizontal acceleration y" causality="local" variability="continuous">
      <Real unit="m/s2" derivative="10"/>
    </ScalarVariable>
    <ScalarVariable name="der(vz)" valueReference="59" description="Derivative of vz: vertical acceleration (0 while resting on the ground)" causality="local" variability="continuous">
      <Real unit="m/s2" derivative="11"/>
    </ScalarVariable>
    <ScalarVariable name="der(phi)" valueReference="60" description="Derivative of phi: omega_x" causality="local" variability="continuous">
      <Real unit="rad/s" derivative="13"/>
    </ScalarVariable>
    <ScalarVariable name="der(theta)" valueReference="61" description="Derivative of theta: omega_y" causality="local" variability="continuous">
      <Real unit="rad/s" derivative="14"/>
    </ScalarVariable>
    <ScalarVariable name="der(psi)" valueReference="62" description="Derivative of psi: omega_z" causality="local" variability="continuous">
      <Real unit="rad/s" derivative="15"/>
    </ScalarVariable>
    <ScalarVariable name="der(omega_x)" valueReference="63" description="Derivative of omega_x (eq. 2)" causality="local" variability="continuous">
      <Real unit="rad/s2" derivative="16"/>
    </ScalarVariable>
    <ScalarVariable name="der(omega_y)" valueReference="64" description="Derivative of omega_y (eq. 2)" causality="local" variability="continuous">
      <Real unit="rad/s2" derivative="17"/>
    </ScalarVariable>
    <ScalarVariable name="der(omega_z)" valueReference="65" description="Derivative of omega_z (eq. 2)" causality="local" variability="continuous">
      <Real unit="rad/s2" derivative="18"/>
    </ScalarVariable>
    <ScalarVariable name="der(thrust_actual)" valueReference="66" description="Derivative of thrust_actual: (clamped command - thrust_actual)/motor_tau (0 when motor_tau = 0)" causality="local" variability="continuous">
      <Real unit="N/s" derivative="54"/>
    </ScalarVariable>
    <ScalarVariable name="ground_gap" valueReference="67" description="Event indicator of the touch-down (Model Exchange): z + 1e-9 m while flying with ground = true, 1 otherwise; the vehicle reaches the ground where it crosses 0 (the event puts it on z = 0)" causality="local" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="lift_margin" valueReference="68" description="Event indicator of the lift-off (Model Exchange): while resting on the ground, the vertical acceleration the thrust would give at rest minus 1e-9 m/s2 (lift-off where it crosses 0), -1 otherwise" causality="local" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
    </Outputs>
    <Derivatives>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="6" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="7" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="8" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="9" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="10" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="11" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="12" dependencies="1 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="13" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="14" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="15" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="16" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="17" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="18" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="19" dependencies="21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="20" dependencies="5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="54" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="55" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="56" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="57" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="58" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="59" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="60" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="61" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="62" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="63" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="64" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="65" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="66" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="67" dependencies="1 2 3 4 5 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
