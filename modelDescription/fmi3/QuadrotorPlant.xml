<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="QuadrotorPlant" instantiationToken="{f1322227-5520-4388-95b7-09a54a359beb}" description="Rigid-body quadrotor with variable payload (eq. 1-2 of the LR-SMC paper, Table 1 drag), vertical disturbance, optional motor lag and ground contact; Co-Simulation: classical RK4 at a fixed internal step, split exactly at payload events; Model Exchange: the same equations for the importer&apos;s integrator, payload events as time events, the ground as state events" author="Hoverload" version="0.1.0" generationTool="Hoverload fmu-build 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="QuadrotorPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="QuadrotorPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Category name="logStatusWarning" description="Messages of calls that returned fmi3Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that returned fmi3Discard (refused values, failed steps)"/>
    <Category name="logStatusError" description="Messages of calls that returned fmi3Error"/>
    <Category name="logStatusFatal" description="Messages of calls that returned fmi3Fatal"/>
    <Category name="logAll" description="All of the categories above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="69" description="Simulation time (the independent variable)" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="thrust" valueReference="0" description="Commanded total thrust of the four rotors, along the body z axis (limited to [0, thrust_max]; held over the step)" causality="input" variability="continuous" initial="exact" unit="N" start="0"/>
    <Float64 name="tau_x" valueReference="1" description="Body torque about the x (roll) axis, held over the step" causality="input" variability="continuous" initial="exact" unit="N.m" start="0"/>
    <Float64 name="tau_y" valueReference="2" description="Body torque about the y (pitch) axis, held over the step" causality="input" variability="continuous" initial="exact" unit="N.m" start="0"/>
    <Float64 name="tau_z" valueReference="3" description="Body torque about the z (yaw) axis, held over the step" causality="input" variability="continuous" initial="exact" unit="N.m" start="0"/>
    <Float64 name="d_ext" valueReference="4" description="Extra vertical force added to d(t), for masters that inject their own disturbance; held over the step" causality="input" variability="continuous" initial="exact" unit="N" start="0"/>
    <Float64 name="x" valueReference="5" description="Position x (earth frame) at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="y" valueReference="6" description="Position y (earth frame) at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="z" valueReference="7" description="Altitude z (earth frame, up positive) at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="m" reinit="true"/>
    <Float64 name="vx" valueReference="8" description="Velocity x at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="vy" valueReference="9" description="Velocity y at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="vz" valueReference="10" description="Vertical velocity at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="m/s" reinit="true"/>
    <Float64 name="az" valueReference="11" description="Vertical acceleration at the end of the last step with the held inputs (0 while resting on the ground)" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="phi" valueReference="12" description="Roll angle at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="theta" valueReference="13" description="Pitch angle at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="psi" valueReference="14" description="Yaw angle at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="omega_x" valueReference="15" description="Roll rate phi&apos; (Euler angle rate, eq. 2) at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="omega_y" valueReference="16" description="Pitch rate theta&apos; (Euler angle rate, eq. 2) at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="omega_z" valueReference="17" description="Yaw rate psi&apos; (Euler angle rate, eq. 2) at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="mass" valueReference="18" description="Total mass m(t) at the end of the last step (m_start plus the payload events so far)" causality="output" variability="continuous" initial="calculated" unit="kg"/>
    <Float64 name="d" valueReference="19" description="Vertical disturbance now acting: d_bias + d_amplitude*sin(d_omega*t + d_phase) + d_ext at the end of the last step" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="m_start" valueReference="20" description="Mass at the start, before any payload event (Table 1)" causality="parameter" variability="fixed" initial="exact" unit="kg" min="1e-6" start="2"/>
    <Float64 name="l" valueReference="21" description="Arm length (Table 1); documentation and torque mixing only: the inputs are torques, so l does not enter the equations" causality="parameter" variability="fixed" initial="exact" unit="m" min="0" start="0.2"/>
    <Float64 name="Ixx" valueReference="22" description="Moment of inertia about the body x axis (Table 1)" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="1e-9" start="1.25"/>
    <Float64 name="Iyy" valueReference="23" description="Moment of inertia about the body y axis (Table 1)" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="1e-9" start="1.25"/>
    <Float64 name="Izz" valueReference="24" description="Moment of inertia about the body z axis (Table 1)" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="1e-9" start="2.5"/>
    <Float64 name="kd_x" valueReference="25" description="Linear drag coefficient on vx (Table 1)" causality="parameter" variability="tunable" initial="exact" unit="N.s/m" min="0" start="0.01"/>
    <Float64 name="kd_y" valueReference="26" description="Linear drag coefficient on vy (Table 1)" causality="parameter" variability="tunable" initial="exact" unit="N.s/m" min="0" start="0.01"/>
    <Float64 name="kd_z" valueReference="27" description="Linear drag coefficient on vz (Table 1)" causality="parameter" variability="tunable" initial="exact" unit="N.s/m" min="0" start="0.01"/>
    <Float64 name="kd_phi" valueReference="28" description="Rotational drag coefficient on the roll rate (Table 1)" causality="parameter" variability="tunable" initial="exact" unit="N.m.s" min="0" start="0.012"/>
    <Float64 name="kd_theta" valueReference="29" description="Rotational drag coefficient on the pitch rate (Table 1)" causality="parameter" variability="tunable" initial="exact" unit="N.m.s" min="0" start="0.012"/>
    <Float64 name="kd_psi" valueReference="30" description="Rotational drag coefficient on the yaw rate (Table 1)" causality="parameter" variability="tunable" initial="exact" unit="N.m.s" min="0" start="0.012"/>
    <Float64 name="g" valueReference="31" description="Gravitational acceleration" causality="parameter" variability="fixed" initial="exact" unit="m/s2" min="0" max="100" start="9.8"/>
    <Float64 name="z_start" valueReference="32" description="Initial altitude (&gt;= 0 when ground is true)" causality="parameter" variability="fixed" initial="exact" unit="m" start="0"/>
    <Float64 name="vz_start" valueReference="33" description="Initial vertical velocity" causality="parameter" variability="fixed" initial="exact" unit="m/s" start="0"/>
    <Float64 name="phi_start" valueReference="34" description="Initial roll angle" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0"/>
    <Float64 name="theta_start" valueReference="35" description="Initial pitch angle" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0"/>
    <Float64 name="psi_start" valueReference="36" description="Initial yaw angle" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0"/>
    <Float64 name="load_time_1" valueReference="37" description="Time of payload event 1: the mass changes by load_delta_1 exactly at this time (no effect while load_delta_1 = 0)" causality="parameter" variability="tunable" initial="exact" unit="s" start="0"/>
    <Float64 name="load_delta_1" valueReference="38" description="Mass change of payload event 1 (positive: load picked up, negative: released; 0: no event)" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0"/>
    <Float64 name="load_time_2" valueReference="39" description="Time of payload event 2: the mass changes by load_delta_2 exactly at this time (no effect while load_delta_2 = 0)" causality="parameter" variability="tunable" initial="exact" unit="s" start="0"/>
    <Float64 name="load_delta_2" valueReference="40" description="Mass change of payload event 2 (positive: load picked up, negative: released; 0: no event)" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0"/>
    <Float64 name="load_time_3" valueReference="41" description="Time of payload event 3: the mass changes by load_delta_3 exactly at this time (no effect while load_delta_3 = 0)" causality="parameter" variability="tunable" initial="exact" unit="s" start="0"/>
    <Float64 name="load_delta_3" valueReference="42" description="Mass change of payload event 3 (positive: load picked up, negative: released; 0: no event)" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0"/>
    <Float64 name="load_time_4" valueReference="43" description="Time of payload event 4: the mass changes by load_delta_4 exactly at this time (no effect while load_delta_4 = 0)" causality="parameter" variability="tunable" initial="exact" unit="s" start="0"/>
    <Float64 name="load_delta_4" valueReference="44" description="Mass change of payload event 4 (positive: load picked up, negative: released; 0: no event)" causality="parameter" variability="tunable" initial="exact" unit="kg" start="0"/>
    <Float64 name="d_bias" valueReference="45" description="Constant part of the vertical disturbance d(t)" causality="parameter" variability="tunable" initial="exact" unit="N" min="-1e7" max="1e7" start="0"/>
    <Float64 name="d_amplitude" valueReference="46" description="Amplitude of the sinusoidal part of d(t) = d_bias + d_amplitude*sin(d_omega*t + d_phase)" causality="parameter" variability="tunable" initial="exact" unit="N" min="-1e7" max="1e7" start="0"/>
    <Float64 name="d_omega" valueReference="47" description="Angular frequency of the sinusoidal part of d(t)" causality="parameter" variability="tunable" initial="exact" unit="rad/s" min="-1000000" max="1000000" start="0"/>
    <Float64 name="d_phase" valueReference="48" description="Phase of the sinusoidal part of d(t) at t = 0" causality="parameter" variability="tunable" initial="exact" unit="rad" start="0"/>
    <Float64 name="thrust_max" valueReference="49" description="Upper thrust limit (the lower limit is 0; default: effectively none)" causality="parameter" variability="tunable" initial="exact" unit="N" min="0" start="1000000"/>
    <Float64 name="motor_tau" valueReference="50" description="Time constant of the first-order motor lag between the commanded and the actual thrust (0: no lag)" causality="parameter" variability="fixed" initial="exact" unit="s" min="0" start="0"/>
    <Boolean name="ground" valueReference="51" description="True: the vehicle rests on z = 0 while the thrust cannot lift it and never falls through the ground" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="internal_step" valueReference="52" description="Longest RK4 sub-step: a communication step is split at payload events and each part into equal sub-steps no longer than this" causality="parameter" variability="fixed" initial="exact" unit="s" min="1e-6" max="1" start="0.001"/>
    <Float64 name="thrust_actual" valueReference="53" description="Thrust the rotors produce: the motor lag state (with motor_tau = 0 it is not lagged and equals the clamped command at the last step; as a Model Exchange state it then has derivative 0 and is unused)" causality="local" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="der(x)" valueReference="54" description="Derivative of x: vx" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="5"/>
    <Float64 name="der(y)" valueReference="55" description="Derivative of y: vy" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="6"/>
    <Float64 name="der(z)" valueReference="56" description="Derivative of z: vz (0 while resting on the ground)" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="7"/>
    <Float64 name="der(vx)" valueReference="57" description="Derivative of vx: horizontal acceleration x" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="8"/>
    <Float64 name="der(vy)" valueReference="58" description="Derivative of vy: horizontal acceleration y" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="9"/>
    <Float64 name="der(vz)" valueReference="59" description="Derivative of vz: vertical acceleration (0 while resting on the ground)" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="10"/>
    <Float64 name="der(phi)" valueReference="60" description="Derivative of phi: omega_x" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="12"/>
    <Float64 name="der(theta)" valueReference="61" description="Derivative of theta: omega_y" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="13"/>
    <Float64 name="der(psi)" valueReference="62" description="Derivative of psi: omega_z" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="14"/>
    <Float64 name="der(omega_x)" valueReference="63" description="Derivative of omega_x (eq. 2)" causality="local" variability="continuous" initial="calculated" unit="rad/s2" derivative="15"/>
    <Float64 name="der(omega_y)" valueReference="64" description="Derivative of omega_y (eq. 2)" causality="local" variability="continuous" initial="calculated" unit="rad/s2" derivative="16"/>
    <Float64 name="der(omega_z)" valueReference="65" description="Derivative of omega_z (eq. 2)" causality="local" variability="continuous" initial="calculated" unit="rad/s2" derivative="17"/>
    <Float64 name="der(thrust_actual)" valueReference="66" description="Derivative of thrust_actual: (clamped command - thrust_actual)/motor_tau (0 when motor_tau = 0)" causality="local" variability="continuous" initial="calculated" unit="N/s" derivative="53"/>
    <Float64 name="ground_gap" valueReference="67" description="Event indicator of the touch-down (Model Exchange): z + 1e-9 m while flying with ground = true, 1 otherwise; the vehicle reaches the ground where it crosses 0 (the event puts it on z = 0)" causality="local" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="lift_margin" valueReference="68" description="Event indicator of the lift-off (Model Exchange): while resting on the ground, the vertical acceleration the thrust would give at rest minus 1e-9 m/s2 (lift-off where it crosses 0), -1 otherwise" causality="local" variability="continuous" initial="calculated" unit="m/s2"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="5"/>
    <Output valueReference="6"/>
    <Output valueReference="7"/>
    <Output valueReference="8"/>
    <Output valueReference="9"/>
    <Output valueReference="10"/>
    <Output valueReference="11"/>
    <Output valueReference="12"/>
    <Output valueReference="13"/>
    <Output valueReference="14"/>
    <Output valueReference="15"/>
    <Output valueReference="16"/>
    <Output valueReference="17"/>
    <Output valueReference="18"/>
    <Output valueReference="19"/>
    <ContinuousStateDerivative valueReference="54"/>
    <ContinuousStateDerivative valueReference="55"/>
    <ContinuousStateDerivative valueReference="56"/>
    <ContinuousStateDerivative valueReference="57"/>
    <ContinuousStateDerivative valueReference="58"/>
    <ContinuousStateDerivative valueReference="59"/>
    <ContinuousStateDerivative valueReference="60"/>
    <ContinuousStateDerivative valueReference="61"/>
    <ContinuousStateDerivative valueReference="62"/>
    <ContinuousStateDerivative valueReference="63"/>
    <ContinuousStateDerivative valueReference="64"/>
    <ContinuousStateDerivative valueReference="65"/>
    <ContinuousStateDerivative valueReference="66"/>
    <InitialUnknown valueReference="5" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="6" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="7" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="8" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="9" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="10" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="11" dependencies="0 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="12" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="13" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="14" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="15" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="16" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="17" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="18" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="19" dependencies="4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="53" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="54" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="55" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="56" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="57" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="58" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="59" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="60" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="61" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="62" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="63" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="64" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="65" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <InitialUnknown valueReference="66" dependencies="0 1 2 3 4 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52"/>
    <EventIndicator valueReference="67"/>
    <EventIndicator valueReference="68"/>
  </ModelStructure>
</fmiModelDescription>
