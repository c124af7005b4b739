<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AltitudeController" guid="{3b8f1e6c-d2a7-4c59-9e04-5f7a2c61b8d3}" description="Quadrotor altitude controller for variable payloads: learning-rate sliding-mode control (LR-SMC) with online mass and disturbance estimation, and a super-twisting baseline" author="Hoverload" version="0.1.0" generationTool="Hoverload fmu-build 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AltitudeController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Law" description="Control law computing the thrust">
      <Enumeration>
        <Item name="lrsmc" value="1" description="Learning-rate sliding-mode control with mass and disturbance estimation (the paper&apos;s controller)"/>
        <Item name="stsmc" value="2" description="Super-twisting sliding-mode baseline with fixed nominal mass (eq. 29)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="DerivativeForm" description="Form of the time derivative of the power term beta*P(e)">
      <Enumeration>
        <Item name="exact" value="1" description="beta*r*|e|^(r-1)*e&apos;, the true derivative (default)"/>
        <Item name="printed" value="2" description="beta*r*e^r*e&apos; as eqs. 15/21 print it (diverges on reference steps)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Adaptation" description="When the estimator of eq. 26 integrates">
      <Enumeration>
        <Item name="boundary_layer" value="1" description="Only while |s| &lt;= delta (default)"/>
        <Item name="always" value="2" description="Always, the paper as printed (diverges on reference steps)"/>
        <Item name="off" value="3" description="Never: m_hat and d_hat stay at their start values"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="AntiWindup" description="What a thrust limit does to the estimators (m_hat, d_hat; the super-twisting integral)">
      <Enumeration>
        <Item name="freeze" value="1" description="Hold them over a step where the unlimited command is beyond a limit and their update would push it further (default)"/>
        <Item name="off" value="2" description="Integrate whatever the limit (v1; winds up at a limit)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Regressor" description="Regressor rho of the mass law m_hat&apos; = -gamma2*s*rho">
      <Enumeration>
        <Item name="desired" value="1" description="rho = g + az_ref, on the reference trajectory: unbiased by sensor noise (default)"/>
        <Item name="command" value="2" description="rho = u_hat_1z, eq. 26 as printed (v1; sensor noise makes m_hat drift up)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Observer" description="State observer in front of the law: what z and vz the law runs on">
      <Enumeration>
        <Item name="kalman" value="1" description="Three-state Kalman filter (altitude, vertical velocity, acceleration bias) predicted with the law&apos;s own command (default)"/>
        <Item name="off" value="2" description="The law on the measured z and vz (v2; for a master that already feeds filtered estimates)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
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
    <ScalarVariable name="z" valueReference="0" description="Measured altitude (up positive)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="vz" valueReference="1" description="Measured vertical velocity" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="z_ref" valueReference="2" description="Reference altitude" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="vz_ref" valueReference="3" description="Reference vertical velocity" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="az_ref" valueReference="4" description="Reference vertical acceleration (feed-forward)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="5" description="Roll angle, for tilt compensation" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="6" description="Pitch angle, for tilt compensation" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="thrust" valueReference="7" description="Commanded total thrust, tilt-compensated and limited (held over the step)" causality="output" variability="discrete">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="m_hat" valueReference="8" description="Mass estimate used for the held thrust (a total thrust-bias estimate, see documentation; m_nominal under stsmc)" causality="output" variability="discrete">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="d_hat" valueReference="9" description="Vertical disturbance estimate used for the held thrust (0 under stsmc)" causality="output" variability="discrete">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="s" valueReference="10" description="Sliding variable of the selected law at the sample" causality="output" variability="discrete">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="e" valueReference="11" description="Altitude error z_hat - z_ref at the sample (z - z_ref with observer = off)" causality="output" variability="discrete">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="saturated" valueReference="12" description="The unlimited thrust command was outside [thrust_min, thrust_max]" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="law" valueReference="13" description="Control law: lrsmc (1) or stsmc (2)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Law" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="a0" valueReference="14" description="Constant part of the learning-rate coefficient a = a0 + alpha*|e&apos;| (eq. 5)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" min="0" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="b" valueReference="15" description="Base of the learning rate alpha = b^|e&apos;| - 1 (eq. 5)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="beta" valueReference="16" description="Gain of the power term beta*sign(e)|e|^r of the surface (eq. 4)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" min="0" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference="17" description="Denominator of the exponent r = q/p" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="1e-6" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="q" valueReference="18" description="Numerator of the exponent r = q/p (Table 2: r = 3)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="1e-6" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="delta" valueReference="19" description="Boundary-layer thickness of sat(s) (eq. 10); also gates the estimator" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s" min="1e-9" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="k1" valueReference="20" description="Gain of the -k1*|s|^(1/2)*sat(s) reaching term (eq. 9)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m0.5/s1.5" min="0" start="7.5"/>
    </ScalarVariable>
    <ScalarVariable name="k2" valueReference="21" description="Gain of the -k2*asinh(s) reaching term (eq. 9)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2" min="0" start="8"/>
    </ScalarVariable>
    <ScalarVariable name="gamma1" valueReference="22" description="Adaptation gain of d_hat: d_hat&apos; = gamma1*s (eq. 26)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.s/m" min="0" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="gamma2" valueReference="23" description="Adaptation gain of m_hat: m_hat&apos; = -gamma2*s*rho (eq. 26; rho from regressor)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.s/m2" min="0" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="24" description="Gravitational acceleration" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2" min="0" max="100" start="9.8"/>
    </ScalarVariable>
    <ScalarVariable name="m_hat_start" valueReference="25" description="Initial mass estimate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1e-6" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="d_hat_start" valueReference="26" description="Initial disturbance estimate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="m_hat_min" valueReference="27" description="Lower projection bound of m_hat" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" min="1e-6" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="m_hat_max" valueReference="28" description="Upper projection bound of m_hat" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" min="1e-6" start="1000"/>
    </ScalarVariable>
    <ScalarVariable name="derivative_form" valueReference="29" description="Derivative of the power term: exact (1) or printed (2)" causality="parameter" variability="tunable" initial="exact">
      <Enumeration declaredType="DerivativeForm" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="adaptation" valueReference="30" description="Estimator gating: boundary_layer (1), always (2) or off (3)" causality="parameter" variability="tunable" initial="exact">
      <Enumeration declaredType="Adaptation" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="singularity_floor" valueReference="31" description="Floor of |e| in |e|^(r-1) when r &lt; 1" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" min="1e-12" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="beta_st" valueReference="32" description="Surface gain of the super-twisting baseline: s = e&apos; + beta_st*e (eq. 29)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" min="0" start="1.25"/>
    </ScalarVariable>
    <ScalarVariable name="k3" valueReference="33" description="Gain of the -k3*|s|^(1/2)*sign(s) term of the baseline (eq. 29)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m0.5/s1.5" min="0" start="3.5"/>
    </ScalarVariable>
    <ScalarVariable name="k4" valueReference="34" description="Gain of the -k4*integral(sign(s)) term of the baseline (eq. 29)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s3" min="0" start="6"/>
    </ScalarVariable>
    <ScalarVariable name="m_nominal" valueReference="35" description="Fixed mass assumed by the baseline (it is told nothing about the load)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" min="1e-6" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="thrust_min" valueReference="36" description="Lower thrust limit" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="thrust_max" valueReference="37" description="Upper thrust limit (default: effectively none)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N" start="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="cos_tilt_min" valueReference="38" description="Floor of cos(phi)*cos(theta) in the tilt compensation" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0.001" max="1" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="anti_windup" valueReference="39" description="Estimators at a thrust limit: freeze (1, held while the limit is pushed into) or off (2, v1)" causality="parameter" variability="tunable" initial="exact">
      <Enumeration declaredType="AntiWindup" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="regressor" valueReference="40" description="Regressor rho of the mass law: desired (1, g + az_ref) or command (2, u_hat_1z as printed, v1)" causality="parameter" variability="tunable" initial="exact">
      <Enumeration declaredType="Regressor" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="observer" valueReference="41" description="Front end of the law: kalman (1, three-state Kalman filter on z, vz) or off (2, the measured z, vz as in v2)" causality="parameter" variability="tunable" initial="exact">
      <Enumeration declaredType="Observer" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="sigma_z" valueReference="42" description="Altitude measurement noise standard deviation the observer assumes" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" min="1e-9" max="1e9" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="sigma_vz" valueReference="43" description="Vertical velocity measurement noise standard deviation the observer assumes" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s" min="1e-9" max="1e9" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="q_accel" valueReference="44" description="Observer process noise: intensity of the acceleration the command model misses (Q = q_accel^2*h on vz)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s1.5" min="0" max="1e9" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="q_bias" valueReference="45" description="Observer process noise: random-walk intensity of the acceleration bias (Q = q_bias^2*h on b_hat)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2.5" min="0" max="1e9" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="z_hat" valueReference="46" description="Altitude the law ran on at the sample: the observer&apos;s estimate (z with observer = off)" causality="output" variability="discrete">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="vz_hat" valueReference="47" description="Vertical velocity the law ran on at the sample: the observer&apos;s estimate (vz with observer = off)" causality="output" variability="discrete">
      <Real unit="m/s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8" dependencies="1 2 3 4 5 6 7 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46"/>
      <Unknown index="9" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46"/>
      <Unknown index="10" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46"/>
      <Unknown index="11" dependencies="1 2 3 4 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46"/>
      <Unknown index="12" dependencies="1 3 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46"/>
      <Unknown index="13" dependencies="1 2 3 4 5 6 7 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46"/>
      <Unknown index="47" dependencies="1 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46"/>
      <Unknown index="48" dependencies="2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
