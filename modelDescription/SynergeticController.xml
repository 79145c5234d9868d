<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SynergeticController" guid="{2ab4ae8c-8ed1-4438-d7ea-9c54eaa818fd}" description="Synergetic (ADAR) controller on serial invariant manifolds for a flexible joint" author="The flexjoint-fmu authors" version="0.1.0" copyright="Copyright (c) 2026 The flexjoint-fmu authors" license="MIT" generationTool="flexjoint-fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="SynergeticController" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="SynergeticController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="rad/s3">
      <BaseUnit s="-3" rad="1"/>
    </Unit>
    <Unit name="rad/s4">
      <BaseUnit s="-4" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls refused or failed with fmi2Error or fmi2Fatal, with the reason"/>
    <Category name="logStatusWarning" description="Calls that succeeded with fmi2Warning, with the reason"/>
    <Category name="logStatusDiscard" description="Steps discarded with fmi2Discard, with the reason"/>
    <Category name="logCalls" description="Every FMI function call and the state it was made in (verbose)"/>
    <Category name="logSamples" description="Each sample a sampled controller (Ts &gt; 0) takes: its instant and which inputs it used"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <!-- Index 1 -->
    <ScalarVariable name="q1" valueReference="0" description="Measured link angle q1" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 2 -->
    <ScalarVariable name="dq1" valueReference="1" description="Measured link angular velocity" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- Index 3 -->
    <ScalarVariable name="q2" valueReference="2" description="Measured motor angle q2" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 4 -->
    <ScalarVariable name="dq2" valueReference="3" description="Measured motor angular velocity" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- Index 5 -->
    <ScalarVariable name="xd" valueReference="4" description="Desired link angle" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 6 -->
    <ScalarVariable name="dxd" valueReference="5" description="First time derivative of xd" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- Index 7 -->
    <ScalarVariable name="d2xd" valueReference="6" description="Second time derivative of xd" causality="input" variability="continuous">
      <Real unit="rad/s2" start="0"/>
    </ScalarVariable>
    <!-- Index 8 -->
    <ScalarVariable name="d3xd" valueReference="7" description="Third time derivative of xd" causality="input" variability="continuous">
      <Real unit="rad/s3" start="0"/>
    </ScalarVariable>
    <!-- Index 9 -->
    <ScalarVariable name="d4xd" valueReference="8" description="Fourth time derivative of xd" causality="input" variability="continuous">
      <Real unit="rad/s4" start="0"/>
    </ScalarVariable>
    <!-- Index 10 -->
    <ScalarVariable name="tau" valueReference="9" description="Applied motor torque: tau_cmd limited to +-tau_max" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- Index 11 -->
    <ScalarVariable name="tau_cmd" valueReference="10" description="Torque the law asks for, before the limit" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- Index 12 -->
    <ScalarVariable name="psi3" valueReference="11" description="Outer manifold psi3 (paper: x2 - K (x1 - xd); exact tracking: (x2 - xd&apos;) - K (x1 - xd))" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- Index 13 -->
    <ScalarVariable name="psi2" valueReference="12" description="Middle manifold psi2 = x3 - phi2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- Index 14 -->
    <ScalarVariable name="s1" valueReference="13" description="Inner manifold s1 = x4 - phi1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- Index 15 -->
    <ScalarVariable name="K" valueReference="14" description="Gain of the outer manifold (e1&apos; = K e1 on it) (valid: &lt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" max="0" start="-31"/>
    </ScalarVariable>
    <!-- Index 16 -->
    <ScalarVariable name="T1" valueReference="15" description="Time constant of s1 (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" min="0" start="0.2"/>
    </ScalarVariable>
    <!-- Index 17 -->
    <ScalarVariable name="T2" valueReference="16" description="Time constant of psi2 (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" min="0" start="0.2"/>
    </ScalarVariable>
    <!-- Index 18 -->
    <ScalarVariable name="T3" valueReference="17" description="Time constant of psi3 (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" min="0" start="0.3"/>
    </ScalarVariable>
    <!-- Index 19 -->
    <ScalarVariable name="exact_tracking" valueReference="18" description="false: the paper&apos;s outer manifold psi3 = x2 - K (x1 - xd), which lags a moving reference; true: psi3 = (x2 - xd&apos;) - K (x1 - xd), which tracks it exactly" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- Index 20 -->
    <ScalarVariable name="tau_max" valueReference="19" description="Torque limit: the applied torque is clamped to +-tau_max (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m" min="0" start="10"/>
    </ScalarVariable>
    <!-- Index 21 -->
    <ScalarVariable name="Ts" valueReference="20" description="Sample period of the digital controller: 0 = evaluated at every call (direct feedthrough); &gt; 0 = sampled at start time + n Ts and held" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" displayUnit="ms" min="0" start="0"/>
    </ScalarVariable>
    <!-- Index 22 -->
    <ScalarVariable name="m" valueReference="21" description="Link mass assumed by the law" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 23 -->
    <ScalarVariable name="l" valueReference="22" description="Centre-of-mass distance assumed by the law" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 24 -->
    <ScalarVariable name="g" valueReference="23" description="Gravity assumed by the law" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2" min="0" start="9.81"/>
    </ScalarVariable>
    <!-- Index 25 -->
    <ScalarVariable name="I" valueReference="24" description="Link inertia assumed by the law (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 26 -->
    <ScalarVariable name="J" valueReference="25" description="Motor inertia assumed by the law (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 27 -->
    <ScalarVariable name="k" valueReference="26" description="Joint stiffness assumed by the law (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" min="0" start="50"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies="1 2 3 4 5 6 7 8 9"/>
      <Unknown index="11" dependencies="1 2 3 4 5 6 7 8 9"/>
      <Unknown index="12" dependencies="1 2 3 4 5 6 7 8 9"/>
      <Unknown index="13" dependencies="1 2 3 4 5 6 7 8 9"/>
      <Unknown index="14" dependencies="1 2 3 4 5 6 7 8 9"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
