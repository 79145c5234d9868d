<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FlexibleJointDrive" instantiationToken="{cdfe3f58-cb3e-65eb-0446-4a7e1fb3e7ac}" description="Motor rotor and torsion spring of a flexible joint, torque-driven, for a host that models the link" author="The flexjoint-fmu authors" version="0.1.0" copyright="Copyright (c) 2026 The flexjoint-fmu authors" license="MIT" generationTool="flexjoint-fmu 0.1.0">
  <ModelExchange modelIdentifier="FlexibleJointDrive" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="FlexibleJointDrive" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
  <TypeDefinitions>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="N.m.s/rad" unit="N.m.s/rad"/>
    <Float64Type name="N.m/rad" unit="N.m/rad"/>
    <Float64Type name="kg.m2" unit="kg.m2"/>
    <Float64Type name="rad in deg" unit="rad" displayUnit="deg"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="s in ms" unit="s" displayUnit="ms"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls refused or failed with fmi3Error or fmi3Fatal, with the reason"/>
    <Category name="logStatusWarning" description="Calls that succeeded with fmi3Warning, with the reason"/>
    <Category name="logStatusDiscard" description="Steps discarded with fmi3Discard, with the reason"/>
    <Category name="logCalls" description="Every FMI function call and the state it was made in (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="14" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="q2" valueReference="0" description="Motor angle q2" causality="output" variability="continuous" initial="calculated" declaredType="rad in deg"/>
    <Float64 name="dq2" valueReference="1" description="Motor angular velocity dq2/dt" causality="output" variability="continuous" initial="calculated" declaredType="rad/s"/>
    <Float64 name="tau_spring" valueReference="2" description="Torque the spring puts on the link: k (q2 - q1) + d (dq2 - dq1); the rotor feels its opposite" causality="output" variability="continuous" initial="calculated" declaredType="N.m"/>
    <Float64 name="tau" valueReference="3" description="Motor torque applied to the motor shaft, held over each step" causality="input" variability="continuous" declaredType="N.m" start="0"/>
    <Float64 name="q1" valueReference="4" description="Link angle q1, from the model that carries the link, held over each step" causality="input" variability="continuous" declaredType="rad in deg" start="0"/>
    <Float64 name="dq1" valueReference="5" description="Link angular velocity dq1/dt, from the model that carries the link, held over each step" causality="input" variability="continuous" declaredType="rad/s" start="0"/>
    <Float64 name="J" valueReference="6" description="Motor rotor inertia (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="kg.m2" min="0" start="1"/>
    <Float64 name="k" valueReference="7" description="Torsional stiffness of the joint (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="N.m/rad" min="0" start="50"/>
    <Float64 name="d" valueReference="8" description="Viscous damping of the spring, between rotor and link (none in the paper)" causality="parameter" variability="tunable" initial="exact" declaredType="N.m.s/rad" min="0" start="0"/>
    <Float64 name="max_step" valueReference="9" description="Largest internal RK4 sub-step; each communication step is split into equal sub-steps no longer than this (valid: in (0, 1])" causality="parameter" variability="tunable" initial="exact" declaredType="s in ms" min="0" max="1" start="0.001"/>
    <Float64 name="q2_0" valueReference="10" description="Initial motor angle q2 at the start time" causality="parameter" variability="fixed" initial="exact" declaredType="rad in deg" start="0"/>
    <Float64 name="dq2_0" valueReference="11" description="Initial motor angular velocity dq2 at the start time" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0"/>
    <Float64 name="der(q2)" valueReference="12" description="Time derivative of q2" causality="local" variability="continuous" initial="calculated" declaredType="rad/s" derivative="0"/>
    <Float64 name="der(dq2)" valueReference="13" description="Time derivative of dq2 (motor angular acceleration)" causality="local" variability="continuous" initial="calculated" declaredType="rad/s2" derivative="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies="0"/>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="2" dependencies="0 1 4 5"/>
    <ContinuousStateDerivative valueReference="12"/>
    <ContinuousStateDerivative valueReference="13"/>
    <InitialUnknown valueReference="0"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
  </ModelStructure>
</fmiModelDescription>
