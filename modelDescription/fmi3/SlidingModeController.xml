<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="SlidingModeController" instantiationToken="{f992e5b3-7c61-ae3c-2484-a626f2492f4d}" description="Classical sliding mode controller with a boundary layer for a flexible joint" author="The flexjoint-fmu authors" version="0.1.0" copyright="Copyright (c) 2026 The flexjoint-fmu authors" license="MIT" generationTool="flexjoint-fmu 0.1.0">
  <ModelExchange modelIdentifier="SlidingModeController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="SlidingModeController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1/s2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="1/s3">
      <BaseUnit s="-3"/>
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
  <TypeDefinitions>
    <Float64Type name="1/s" unit="1/s"/>
    <Float64Type name="1/s2" unit="1/s2"/>
    <Float64Type name="1/s3" unit="1/s3"/>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="N.m/rad" unit="N.m/rad"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="kg.m2" unit="kg.m2"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="m/s2" unit="m/s2"/>
    <Float64Type name="rad in deg" unit="rad" displayUnit="deg"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="rad/s3" unit="rad/s3"/>
    <Float64Type name="rad/s4" unit="rad/s4"/>
    <Float64Type name="s in ms" unit="s" displayUnit="ms"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls refused or failed with fmi3Error or fmi3Fatal, with the reason"/>
    <Category name="logStatusWarning" description="Calls that succeeded with fmi3Warning, with the reason"/>
    <Category name="logStatusDiscard" description="Steps discarded with fmi3Discard, with the reason"/>
    <Category name="logCalls" description="Every FMI function call and the state it was made in (verbose)"/>
    <Category name="logSamples" description="Each sample a sampled controller (Ts &gt; 0) takes: its instant and which inputs it used"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="25" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="q1" valueReference="0" description="Measured link angle q1" causality="input" variability="continuous" declaredType="rad in deg" start="0"/>
    <Float64 name="dq1" valueReference="1" description="Measured link angular velocity" causality="input" variability="continuous" declaredType="rad/s" start="0"/>
    <Float64 name="q2" valueReference="2" description="Measured motor angle q2" causality="input" variability="continuous" declaredType="rad in deg" start="0"/>
    <Float64 name="dq2" valueReference="3" description="Measured motor angular velocity" causality="input" variability="continuous" declaredType="rad/s" start="0"/>
    <Float64 name="xd" valueReference="4" description="Desired link angle" causality="input" variability="continuous" declaredType="rad in deg" start="0"/>
    <Float64 name="dxd" valueReference="5" description="First time derivative of xd" causality="input" variability="continuous" declaredType="rad/s" start="0"/>
    <Float64 name="d2xd" valueReference="6" description="Second time derivative of xd" causality="input" variability="continuous" declaredType="rad/s2" start="0"/>
    <Float64 name="d3xd" valueReference="7" description="Third time derivative of xd" causality="input" variability="continuous" declaredType="rad/s3" start="0"/>
    <Float64 name="d4xd" valueReference="8" description="Fourth time derivative of xd" causality="input" variability="continuous" declaredType="rad/s4" start="0"/>
    <Float64 name="tau" valueReference="9" description="Applied motor torque: tau_cmd limited to +-tau_max" causality="output" variability="continuous" initial="calculated" declaredType="N.m"/>
    <Float64 name="tau_cmd" valueReference="10" description="Torque the law asks for, before the limit" causality="output" variability="continuous" initial="calculated" declaredType="N.m"/>
    <Float64 name="sigma" valueReference="11" description="Sliding variable sigma = alpha1 e1 + alpha2 e2 + alpha3 e3 + e4" causality="output" variability="continuous" initial="calculated" declaredType="rad/s3"/>
    <Float64 name="alpha1" valueReference="12" description="Coefficient of e1 in sigma (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="1/s3" min="0" start="27"/>
    <Float64 name="alpha2" valueReference="13" description="Coefficient of e2 in sigma (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="1/s2" min="0" start="27"/>
    <Float64 name="alpha3" valueReference="14" description="Coefficient of e3 in sigma; s^3 + alpha3 s^2 + alpha2 s + alpha1 must be Hurwitz (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" min="0" start="9"/>
    <Float64 name="Gamma" valueReference="15" description="Reaching gain: sigma&apos; = -Gamma sat(sigma / Phi) (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s4" min="0" start="1040"/>
    <Float64 name="Phi" valueReference="16" description="Boundary-layer width of sat(sigma / Phi) (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s3" min="0" start="1"/>
    <Float64 name="tau_max" valueReference="17" description="Torque limit: the applied torque is clamped to +-tau_max (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="N.m" min="0" start="10"/>
    <Float64 name="Ts" valueReference="18" description="Sample period of the digital controller: 0 = evaluated at every call (direct feedthrough); &gt; 0 = sampled at start time + n Ts and held" causality="parameter" variability="fixed" initial="exact" declaredType="s in ms" min="0" start="0"/>
    <Float64 name="m" valueReference="19" description="Link mass assumed by the law" causality="parameter" variability="tunable" initial="exact" declaredType="kg" min="0" start="1"/>
    <Float64 name="l" valueReference="20" description="Centre-of-mass distance assumed by the law" causality="parameter" variability="tunable" initial="exact" declaredType="m" min="0" start="1"/>
    <Float64 name="g" valueReference="21" description="Gravity assumed by the law" causality="parameter" variability="tunable" initial="exact" declaredType="m/s2" min="0" start="9.81"/>
    <Float64 name="I" valueReference="22" description="Link inertia assumed by the law (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="kg.m2" min="0" start="1"/>
    <Float64 name="J" valueReference="23" description="Motor inertia assumed by the law (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="kg.m2" min="0" start="1"/>
    <Float64 name="k" valueReference="24" description="Joint stiffness assumed by the law (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="N.m/rad" min="0" start="50"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="9" dependencies="0 1 2 3 4 5 6 7 8"/>
    <Output valueReference="10" dependencies="0 1 2 3 4 5 6 7 8"/>
    <Output valueReference="11" dependencies="0 1 2 3 4 5 6 7 8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
  </ModelStructure>
</fmiModelDescription>
