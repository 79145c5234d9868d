<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FlexibleJoint" instantiationToken="{236fb94f-ecbf-dedc-55c2-b8162b00ff68}" description="Single flexible-joint manipulator (link and motor coupled by a torsion spring), torque-driven" author="The flexjoint-fmu authors" version="0.1.0" copyright="Copyright (c) 2026 The flexjoint-fmu authors" license="MIT" generationTool="flexjoint-fmu 0.1.0">
  <ModelExchange modelIdentifier="FlexibleJoint" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="FlexibleJoint" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
  <TypeDefinitions>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="N.m/rad" unit="N.m/rad"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="kg.m2" unit="kg.m2"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="m/s2" unit="m/s2"/>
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
    <Float64 name="time" valueReference="21" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="q1" valueReference="0" description="Link angle q1 (x1)" causality="output" variability="continuous" initial="calculated" declaredType="rad in deg"/>
    <Float64 name="dq1" valueReference="1" description="Link angular velocity dq1/dt (x2)" causality="output" variability="continuous" initial="calculated" declaredType="rad/s"/>
    <Float64 name="q2" valueReference="2" description="Motor angle q2 (x3)" causality="output" variability="continuous" initial="calculated" declaredType="rad in deg"/>
    <Float64 name="dq2" valueReference="3" description="Motor angular velocity dq2/dt (x4)" causality="output" variability="continuous" initial="calculated" declaredType="rad/s"/>
    <Float64 name="tau" valueReference="4" description="Motor torque applied to the motor shaft, held over each step" causality="input" variability="continuous" declaredType="N.m" start="0"/>
    <Float64 name="tau_ext" valueReference="5" description="External disturbance torque on the link, held over each step" causality="input" variability="continuous" declaredType="N.m" start="0"/>
    <Float64 name="m" valueReference="6" description="Link mass" causality="parameter" variability="tunable" initial="exact" declaredType="kg" min="0" start="1"/>
    <Float64 name="l" valueReference="7" description="Distance from the joint axis to the link&apos;s centre of mass" causality="parameter" variability="tunable" initial="exact" declaredType="m" min="0" start="1"/>
    <Float64 name="g" valueReference="8" description="Gravitational acceleration" causality="parameter" variability="tunable" initial="exact" declaredType="m/s2" min="0" start="9.81"/>
    <Float64 name="I" valueReference="9" description="Link inertia about the joint axis (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="kg.m2" min="0" start="1"/>
    <Float64 name="J" valueReference="10" description="Motor rotor inertia (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="kg.m2" min="0" start="1"/>
    <Float64 name="k" valueReference="11" description="Torsional stiffness of the joint (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="N.m/rad" min="0" start="50"/>
    <Float64 name="max_step" valueReference="12" description="Largest internal RK4 sub-step; each communication step is split into equal sub-steps no longer than this (not used when the host sets a tolerance) (valid: in (0, 1])" causality="parameter" variability="tunable" initial="exact" declaredType="s in ms" min="0" max="1" start="0.001"/>
    <Float64 name="q1_0" valueReference="13" description="Initial link angle q1 at the start time" causality="parameter" variability="fixed" initial="exact" declaredType="rad in deg" start="0"/>
    <Float64 name="dq1_0" valueReference="14" description="Initial link angular velocity dq1 at the start time" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0"/>
    <Float64 name="q2_0" valueReference="15" description="Initial motor angle q2 at the start time" causality="parameter" variability="fixed" initial="exact" declaredType="rad in deg" start="0"/>
    <Float64 name="dq2_0" valueReference="16" description="Initial motor angular velocity dq2 at the start time" causality="parameter" variability="fixed" initial="exact" declaredType="rad/s" start="0"/>
    <Float64 name="der(q1)" valueReference="17" description="Time derivative of q1" causality="local" variability="continuous" initial="calculated" declaredType="rad/s" derivative="0"/>
    <Float64 name="der(dq1)" valueReference="18" description="Time derivative of dq1 (link angular acceleration)" causality="local" variability="continuous" initial="calculated" declaredType="rad/s2" derivative="1"/>
    <Float64 name="der(q2)" valueReference="19" description="Time derivative of q2" causality="local" variability="continuous" initial="calculated" declaredType="rad/s" derivative="2"/>
    <Float64 name="der(dq2)" valueReference="20" description="Time derivative of dq2 (motor angular acceleration)" causality="local" variability="continuous" initial="calculated" declaredType="rad/s2" derivative="3"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies="0"/>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="2" dependencies="2"/>
    <Output valueReference="3" dependencies="3"/>
    <ContinuousStateDerivative valueReference="17"/>
    <ContinuousStateDerivative valueReference="18"/>
    <ContinuousStateDerivative valueReference="19"/>
    <ContinuousStateDerivative valueReference="20"/>
    <InitialUnknown valueReference="0"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="20"/>
  </ModelStructure>
</fmiModelDescription>
