<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="AltitudeController" instantiationToken="{3b8f1e6c-d2a7-4c59-9e04-5f7a2c61b8d3}" description="Quadrotor altitude controller for variable payloads: learning-rate sliding-mode control (LR-SMC) with online mass and disturbance estimation, and a super-twisting baseline" author="Hoverload" version="0.1.0" generationTool="Hoverload fmu-build 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="AltitudeController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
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
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit factor="1"/>
    </Unit>
    <Unit name="m0.5/s1.5"/>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="kg.s/m2">
      <BaseUnit kg="1" m="-2" s="1"/>
    </Unit>
    <Unit name="m/s3">
      <BaseUnit m="1" s="-3"/>
    </Unit>
    <Unit name="m/s1.5"/>
    <Unit name="m/s2.5"/>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Law" description="Control law computing the thrust">
      <Item name="lrsmc" value="1" description="Learning-rate sliding-mode control with mass and disturbance estimation (the paper&apos;s controller)"/>
      <Item name="stsmc" value="2" description="Super-twisting sliding-mode baseline with fixed nominal mass (eq. 29)"/>
    </EnumerationType>
    <EnumerationType name="DerivativeForm" description="Form of the time derivative of the power term beta*P(e)">
      <Item name="exact" value="1" description="beta*r*|e|^(r-1)*e&apos;, the true derivative (default)"/>
      <Item name="printed" value="2" description="beta*r*e^r*e&apos; as eqs. 15/21 print it (diverges on reference steps)"/>
    </EnumerationType>
    <EnumerationType name="Adaptation" description="When the estimator of eq. 26 integrates">
      <Item name="boundary_layer" value="1" description="Only while |s| &lt;= delta (default)"/>
      <Item name="always" value="2" description="Always, the paper as printed (diverges on reference steps)"/>
      <Item name="off" value="3" description="Never: m_hat and d_hat stay at their start values"/>
    </EnumerationType>
    <EnumerationType name="AntiWindup" description="What a thrust limit does to the estimators (m_hat, d_hat; the super-twisting integral)">
      <Item name="freeze" value="1" description="Hold them over a step where the unlimited command is beyond a limit and their update would push it further (default)"/>
      <Item name="off" value="2" description="Integrate whatever the limit (v1; winds up at a limit)"/>
    </EnumerationType>
    <EnumerationType name="Regressor" description="Regressor rho of the mass law m_hat&apos; = -gamma2*s*rho">
      <Item name="desired" value="1" description="rho = g + az_ref, on the reference trajectory: unbiased by sensor noise (default)"/>
      <Item name="command" value="2" description="rho = u_hat_1z, eq. 26 as printed (v1; sensor noise makes m_hat drift up)"/>
    </EnumerationType>
    <EnumerationType name="Observer" description="State observer in front of the law: what z and vz the law runs on">
      <Item name="kalman" value="1" description="Three-state Kalman filter (altitude, vertical velocity, acceleration bias) predicted with the law&apos;s own command (default)"/>
      <Item name="off" value="2" description="The law on the measured z and vz (v2; for a master that already feeds filtered estimates)"/>
    </EnumerationType>
  </TypeDefinitions>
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
    <Float64 name="time" valueReference="48" description="Simulation time (the independent variable)" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="z" valueReference="0" description="Measured altitude (up positive)" causality="input" variability="continuous" initial="exact" unit="m" start="0"/>
    <Float64 name="vz" valueReference="1" description="Measured vertical velocity" causality="input" variability="continuous" initial="exact" unit="m/s" start="0"/>
    <Float64 name="z_ref" valueReference="2" description="Reference altitude" causality="input" variability="continuous" initial="exact" unit="m" start="0"/>
    <Float64 name="vz_ref" valueReference="3" description="Reference vertical velocity" causality="input" variability="continuous" initial="exact" unit="m/s" start="0"/>
    <Float64 name="az_ref" valueReference="4" description="Reference vertical acceleration (feed-forward)" causality="input" variability="continuous" initial="exact" unit="m/s2" start="0"/>
    <Float64 name="phi" valueReference="5" description="Roll angle, for tilt compensation" causality="input" variability="continuous" initial="exact" unit="rad" start="0"/>
    <Float64 name="theta" valueReference="6" description="Pitch angle, for tilt compensation" causality="input" variability="continuous" initial="exact" unit="rad" start="0"/>
    <Float64 name="thrust" valueReference="7" description="Commanded total thrust, tilt-compensated and limited (held over the step)" causality="output" variability="discrete" initial="calculated" unit="N"/>
    <Float64 name="m_hat" valueReference="8" description="Mass estimate used for the held thrust (a total thrust-bias estimate, see documentation; m_nominal under stsmc)" causality="output" variability="discrete" initial="calculated" unit="kg"/>
    <Float64 name="d_hat" valueReference="9" description="Vertical disturbance estimate used for the held thrust (0 under stsmc)" causality="output" variability="discrete" initial="calculated" unit="N"/>
    <Float64 name="s" valueReference="10" description="Sliding variable of the selected law at the sample" causality="output" variability="discrete" initial="calculated" unit="m/s"/>
    <Float64 name="e" valueReference="11" description="Altitude error z_hat - z_ref at the sample (z - z_ref with observer = off)" causality="output" variability="discrete" initial="calculated" unit="m"/>
    <Boolean name="saturated" valueReference="12" description="The unlimited thrust command was outside [thrust_min, thrust_max]" causality="output" variability="discrete" initial="calculated"/>
    <Enumeration name="law" valueReference="13" description="Control law: lrsmc (1) or stsmc (2)" causality="parameter" variability="fixed" initial="exact" declaredType="Law" start="1"/>
    <Float64 name="a0" valueReference="14" description="Constant part of the learning-rate coefficient a = a0 + alpha*|e&apos;| (eq. 5)" causality="parameter" variability="tunable" initial="exact" unit="1/s" min="0" start="10"/>
    <Float64 name="b" valueReference="15" description="Base of the learning rate alpha = b^|e&apos;| - 1 (eq. 5)" causality="parameter" variability="tunable" initial="exact" unit="1" min="0" start="3"/>
    <Float64 name="beta" valueReference="16" description="Gain of the power term beta*sign(e)|e|^r of the surface (eq. 4)" causality="parameter" variability="tunable" initial="exact" unit="1/s" min="0" start="1.5"/>
    <Float64 name="p" valueReference="17" description="Denominator of the exponent r = q/p" causality="parameter" variability="tunable" initial="exact" unit="1" min="1e-6" start="1"/>
    <Float64 name="q" valueReference="18" description="Numerator of the exponent r = q/p (Table 2: r = 3)" causality="parameter" variability="tunable" initial="exact" unit="1" min="1e-6" start="3"/>
    <Float64 name="delta" valueReference="19" description="Boundary-layer thickness of sat(s) (eq. 10); also gates the estimator" causality="parameter" variability="tunable" initial="exact" unit="m/s" min="1e-9" start="1"/>
    <Float64 name="k1" valueReference="20" description="Gain of the -k1*|s|^(1/2)*sat(s) reaching term (eq. 9)" causality="parameter" variability="tunable" initial="exact" unit="m0.5/s1.5" min="0" start="7.5"/>
    <Float64 name="k2" valueReference="21" description="Gain of the -k2*asinh(s) reaching term (eq. 9)" causality="parameter" variability="tunable" initial="exact" unit="m/s2" min="0" start="8"/>
    <Float64 name="gamma1" valueReference="22" description="Adaptation gain of d_hat: d_hat&apos; = gamma1*s (eq. 26)" causality="parameter" variability="tunable" initial="exact" unit="N.s/m" min="0" start="1.5"/>
    <Float64 name="gamma2" valueReference="23" description="Adaptation gain of m_hat: m_hat&apos; = -gamma2*s*rho (eq. 26; rho from regressor)" causality="parameter" variability="tunable" initial="exact" unit="kg.s/m2" min="0" start="2"/>
    <Float64 name="g" valueReference="24" description="Gravitational acceleration" causality="parameter" variability="tunable" initial="exact" unit="m/s2" min="0" max="100" start="9.8"/>
    <Float64 name="m_hat_start" valueReference="25" description="Initial mass estimate" causality="parameter" variability="fixed" initial="exact" unit="kg" min="1e-6" start="2"/>
    <Float64 name="d_hat_start" valueReference="26" description="Initial disturbance estimate" causality="parameter" variability="fixed" initial="exact" unit="N" start="0"/>
    <Float64 name="m_hat_min" valueReference="27" description="Lower projection bound of m_hat" causality="parameter" variability="tunable" initial="exact" unit="kg" min="1e-6" start="0.05"/>
    <Float64 name="m_hat_max" valueReference="28" description="Upper projection bound of m_hat" causality="parameter" variability="tunable" initial="exact" unit="kg" min="1e-6" start="1000"/>
    <Enumeration name="derivative_form" valueReference="29" description="Derivative of the power term: exact (1) or printed (2)" causality="parameter" variability="tunable" initial="exact" declaredType="DerivativeForm" start="1"/>
    <Enumeration name="adaptation" valueReference="30" description="Estimator gating: boundary_layer (1), always (2) or off (3)" causality="parameter" variability="tunable" initial="exact" declaredType="Adaptation" start="1"/>
    <Float64 name="singularity_floor" valueReference="31" description="Floor of |e| in |e|^(r-1) when r &lt; 1" causality="parameter" variability="tunable" initial="exact" unit="m" min="1e-12" start="0.001"/>
    <Float64 name="beta_st" valueReference="32" description="Surface gain of the super-twisting baseline: s = e&apos; + beta_st*e (eq. 29)" causality="parameter" variability="tunable" initial="exact" unit="1/s" min="0" start="1.25"/>
    <Float64 name="k3" valueReference="33" description="Gain of the -k3*|s|^(1/2)*sign(s) term of the baseline (eq. 29)" causality="parameter" variability="tunable" initial="exact" unit="m0.5/s1.5" min="0" start="3.5"/>
    <Float64 name="k4" valueReference="34" description="Gain of the -k4*integral(sign(s)) term of the baseline (eq. 29)" causality="parameter" variability="tunable" initial="exact" unit="m/s3" min="0" start="6"/>
    <Float64 name="m_nominal" valueReference="35" description="Fixed mass assumed by the baseline (it is told nothing about the load)" causality="parameter" variability="tunable" initial="exact" unit="kg" min="1e-6" start="2"/>
    <Float64 name="thrust_min" valueReference="36" description="Lower thrust limit" causality="parameter" variability="tunable" initial="exact" unit="N" start="0"/>
    <Float64 name="thrust_max" valueReference="37" description="Upper thrust limit (default: effectively none)" causality="parameter" variability="tunable" initial="exact" unit="N" start="1000000"/>
    <Float64 name="cos_tilt_min" valueReference="38" description="Floor of cos(phi)*cos(theta) in the tilt compensation" causality="parameter" variability="tunable" initial="exact" unit="1" min="0.001" max="1" start="0.5"/>
    <Enumeration name="anti_windup" valueReference="39" description="Estimators at a thrust limit: freeze (1, held while the limit is pushed into) or off (2, v1)" causality="parameter" variability="tunable" initial="exact" declaredType="AntiWindup" start="1"/>
    <Enumeration name="regressor" valueReference="40" description="Regressor rho of the mass law: desired (1, g + az_ref) or command (2, u_hat_1z as printed, v1)" causality="parameter" variability="tunable" initial="exact" declaredType="Regressor" start="1"/>
    <Enumeration name="observer" valueReference="41" description="Front end of the law: kalman (1, three-state Kalman filter on z, vz) or off (2, the measured z, vz as in v2)" causality="parameter" variability="tunable" initial="exact" declaredType="Observer" start="1"/>
    <Float64 name="sigma_z" valueReference="42" description="Altitude measurement noise standard deviation the observer assumes" causality="parameter" variability="tunable" initial="exact" unit="m" min="1e-9" max="1e9" start="0.01"/>
    <Float64 name="sigma_vz" valueReference="43" description="Vertical velocity measurement noise standard deviation the observer assumes" causality="parameter" variability="tunable" initial="exact" unit="m/s" min="1e-9" max="1e9" start="0.02"/>
    <Float64 name="q_accel" valueReference="44" description="Observer process noise: intensity of the acceleration the command model misses (Q = q_accel^2*h on vz)" causality="parameter" variability="tunable" initial="exact" unit="m/s1.5" min="0" max="1e9" start="0.5"/>
    <Float64 name="q_bias" valueReference="45" description="Observer process noise: random-walk intensity of the acceleration bias (Q = q_bias^2*h on b_hat)" causality="parameter" variability="tunable" initial="exact" unit="m/s2.5" min="0" max="1e9" start="2"/>
    <Float64 name="z_hat" valueReference="46" description="Altitude the law ran on at the sample: the observer&apos;s estimate (z with observer = off)" causality="output" variability="discrete" initial="calculated" unit="m"/>
    <Float64 name="vz_hat" valueReference="47" description="Vertical velocity the law ran on at the sample: the observer&apos;s estimate (vz with observer = off)" causality="output" variability="discrete" initial="calculated" unit="m/s"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="46" dependencies=""/>
    <Output valueReference="47" dependencies=""/>
    <InitialUnknown valueReference="7" dependencies="0 1 2 3 4 5 6 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45"/>
    <InitialUnknown valueReference="8" dependencies="13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45"/>
    <InitialUnknown valueReference="9" dependencies="13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45"/>
    <InitialUnknown valueReference="10" dependencies="0 1 2 3 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45"/>
    <InitialUnknown valueReference="11" dependencies="0 2 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45"/>
    <InitialUnknown valueReference="12" dependencies="0 1 2 3 4 5 6 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45"/>
    <InitialUnknown valueReference="46" dependencies="0 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45"/>
    <InitialUnknown valueReference="47" dependencies="1 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45"/>
  </ModelStructure>
</fmiModelDescription>
