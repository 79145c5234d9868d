<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FlexibleJointDrive" guid="{07e0e4bd-7554-dd0f-525b-7e670402b398}" description="Motor rotor and torsion spring of a flexible joint, torque-driven, for a host that models the link" author="The flexjoint-fmu authors" version="0.1.0" copyright="Copyright (c) 2026 The flexjoint-fmu authors" license="MIT" generationTool="flexjoint-fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="FlexibleJointDrive" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="FlexibleJointDrive" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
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
    <ScalarVariable name="q2" valueReference="0" description="Motor angle q2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- Index 2 -->
    <ScalarVariable name="dq2" valueReference="1" description="Motor angular velocity dq2/dt" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- Index 3 -->
    <ScalarVariable name="tau_spring" valueReference="2" description="Torque the spring puts on the link: k (q2 - q1) + d (dq2 - dq1); the rotor feels its opposite" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- Index 4 -->
    <ScalarVariable name="tau" valueReference="3" description="Motor torque applied to the motor shaft, held over each step" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- Index 5 -->
    <ScalarVariable name="q1" valueReference="4" description="Link angle q1, from the model that carries the link, held over each step" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 6 -->
    <ScalarVariable name="dq1" valueReference="5" description="Link angular velocity dq1/dt, from the model that carries the link, held over each step" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- Index 7 -->
    <ScalarVariable name="J" valueReference="6" description="Motor rotor inertia (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" min="0" start="1"/>
    </ScalarVariable>
    <!-- Index 8 -->
    <ScalarVariable name="k" valueReference="7" description="Torsional stiffness of the joint (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" min="0" start="50"/>
    </ScalarVariable>
    <!-- Index 9 -->
    <ScalarVariable name="d" valueReference="8" description="Viscous damping of the spring, between rotor and link (none in the paper)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" min="0" start="0"/>
    </ScalarVariable>
    <!-- Index 10 -->
    <ScalarVariable name="max_step" valueReference="9" description="Largest internal RK4 sub-step; each communication step is split into equal sub-steps no longer than this (valid: in (0, 1])" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" displayUnit="ms" min="0" max="1" start="0.001"/>
    </ScalarVariable>
    <!-- Index 11 -->
    <ScalarVariable name="q2_0" valueReference="10" description="Initial motor angle q2 at the start time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 12 -->
    <ScalarVariable name="dq2_0" valueReference="11" description="Initial motor angular velocity dq2 at the start time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- Index 13 -->
    <ScalarVariable name="der(q2)" valueReference="12" description="Time derivative of q2" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="1"/>
    </ScalarVariable>
    <!-- Index 14 -->
    <ScalarVariable name="der(dq2)" valueReference="13" description="Time derivative of dq2 (motor angular acceleration)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies="1"/>
      <Unknown index="2" dependencies="2"/>
      <Unknown index="3" dependencies="1 2 5 6"/>
    </Outputs>
    <Derivatives>
      <Unknown index="13"/>
      <Unknown index="14"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
