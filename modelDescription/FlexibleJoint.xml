<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FlexibleJoint" guid="{d9447bf0-780d-a069-3fda-befc8b0481be}" description="Single flexible-joint manipulator (link and motor coupled by a torsion spring), torque-driven" author="The flexjoint-fmu authors" version="0.1.0" copyright="Copyright (c) 2026 The flexjoint-fmu authors" license="MIT" generationTool="flexjoint-fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="FlexibleJoint" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="FlexibleJoint" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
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
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <!-- Index 1 -->
    <ScalarVariable name="q1" valueReference="0" description="Link angle q1 (x1)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- Index 2 -->
    <ScalarVariable name="dq1" valueReference="1" description="Link angular velocity dq1/dt (x2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- Index 3 -->
    <ScalarVariable name="q2" valueReference="2" description="Motor angle q2 (x3)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- Index 4 -->
    <ScalarVariable name="dq2" valueReference="3" description="Motor angular velocity dq2/dt (x4)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- Index 5 -->
    <ScalarVariable name="tau" valueReference="4" description="Motor torque applied to the motor shaft, held over each step" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- Index 6 -->
    <ScalarVariable name="tau_ext" valueReference="5" description="External disturbance torque on the link, held over each step" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- Index 7 -->
    <ScalarVariable name="m" valueReference="6" description="Link mass" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 8 -->
    <ScalarVariable name="l" valueReference="7" description="Distance from the joint axis to the link&apos;s centre of mass" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 9 -->
    <ScalarVariable name="g" valueReference="8" description="Gravitational acceleration" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2" min="0" start="9.81"/>
    </ScalarVariable>
    <!-- Index 10 -->
    <ScalarVariable name="I" valueReference="9" description="Link inertia about the joint axis (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 11 -->
    <ScalarVariable name="J" valueReference="10" description="Motor rotor inertia (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 12 -->
    <ScalarVariable name="k" valueReference="11" description="Torsional stiffness of the joint (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" min="0" start="50"/>
    </ScalarVariable>
    <!-- Index 13 -->
    <ScalarVariable name="max_step" valueReference="12" description="Largest internal RK4 sub-step; each communication step is split into equal sub-steps no longer than this (not used when the host sets a tolerance) (valid: in (0, 1])" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" displayUnit="ms" min="0" max="1" start="0.001"/>
    </ScalarVariable>
    <!-- Index 14 -->
    <ScalarVariable name="q1_0" valueReference="13" description="Initial link angle q1 at the start time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 15 -->
    <ScalarVariable name="dq1_0" valueReference="14" description="Initial link angular velocity dq1 at the start time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- Index 16 -->
    <ScalarVariable name="q2_0" valueReference="15" description="Initial motor angle q2 at the start time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 17 -->
    <ScalarVariable name="dq2_0" valueReference="16" description="Initial motor angular velocity dq2 at the start time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- Index 18 -->
    <ScalarVariable name="der(q1)" valueReference="17" description="Time derivative of q1" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="1"/>
    </ScalarVariable>
    <!-- Index 19 -->
    <ScalarVariable name="der(dq1)" valueReference="18" description="Time derivative of dq1 (link angular acceleration)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="2"/>
    </ScalarVariable>
    <!-- Index 20 -->
    <ScalarVariable name="der(q2)" valueReference="19" description="Time derivative of q2" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="3"/>
    </ScalarVariable>
    <!-- Index 21 -->
    <ScalarVariable name="der(dq2)" valueReference="20" description="Time derivative of dq2 (motor angular acceleration)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="4"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies="1"/>
      <Unknown index="2" dependencies="2"/>
      <Unknown index="3" dependencies="3"/>
      <Unknown index="4" dependencies="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
