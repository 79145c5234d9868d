<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="SynergeticController" instantiationToken="{fa4c5c3a-b906-5b37-c925-152e67cfaaa1}" description="Synergetic (ADAR) controller on serial invariant manifolds for a flexible joint" author="The flexjoint-fmu authors" version="0.1.0" copyright="Copyright (c) 2026 The flexjoint-fmu authors" license="MIT" generationTool="flexjoint-fmu 0.1.0">
  <ModelExchange modelIdentifier="SynergeticController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="SynergeticController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
  <TypeDefinitions>
    <Float64Type name="1/s" unit="1/s"/>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="N.m/rad" unit="N.m/rad"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="kg.m2" unit="kg.m2"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="m/s2" unit="m/s2"/>
    <Float64Type name="rad" unit="rad"/>
    <Float64Type name="rad in deg" unit="rad" displayUnit="deg"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="rad/s3" unit="rad/s3"/>
    <Float64Type name="rad/s4" unit="rad/s4"/>
    <Float64Type name="s" unit="s"/>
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
    <Float64 name="time" valueReference="27" description="Simulation time" causality="independent" variability="continuous"/>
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
    <Float64 name="psi3" valueReference="11" description="Outer manifold psi3 (paper: x2 - K (x1 - xd); exact tracking: (x2 - xd&apos;) - K (x1 - xd))" causality="output" variability="continuous" initial="calculated" declaredType="rad/s"/>
    <Float64 name="psi2" valueReference="12" description="Middle manifold psi2 = x3 - phi2" causality="output" variability="continuous" initial="calculated" declaredType="rad"/>
    <Float64 name="s1" valueReference="13" description="Inner manifold s1 = x4 - phi1" causality="output" variability="continuous" initial="calculated" declaredType="rad/s"/>
    <Float64 name="K" valueReference="14" description="Gain of the outer manifold (e1&apos; = K e1 on it) (valid: &lt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="1/s" max="0" start="-31"/>
    <Float64 name="T1" valueReference="15" description="Time constant of s1 (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="s" min="0" start="0.2"/>
    <Float64 name="T2" valueReference="16" description="Time constant of psi2 (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="s" min="0" start="0.2"/>
    <Float64 name="T3" valueReference="17" description="Time constant of psi3 (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="s" min="0" start="0.3"/>
    <Boolean name="exact_tracking" valueReference="18" description="false: the paper&apos;s outer manifold psi3 = x2 - K (x1 - xd), which lags a moving reference; true: psi3 = (x2 - xd&apos;) - K (x1 - xd), which tracks it exactly" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="tau_max" valueReference="19" description="Torque limit: the applied torque is clamped to +-tau_max (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="N.m" min="0" start="10"/>
    <Float64 name="Ts" valueReference="20" description="Sample period of the digital controller: 0 = evaluated at every call (direct feedthrough); &gt; 0 = sampled at start time + n Ts and held" causality="parameter" variability="fixed" initial="exact" declaredType="s in ms" min="0" start="0"/>
    <Float64 name="m" valueReference="21" description="Link mass assumed by the law" causality="parameter" variability="tunable" initial="exact" declaredType="kg" min="0" start="1"/>
    <Float64 name="l" valueReference="22" description="Centre-of-mass distance assumed by the law" causality="parameter" variability="tunable" initial="exact" declaredType="m" min="0" start="1"/>
    <Float64 name="g" valueReference="23" description="Gravity assumed by the law" causality="parameter" variability="tunable" initial="exact" declaredType="m/s2" min="0" start="9.81"/>
    <Float64 name="I" valueReference="24" description="Link inertia assumed by the law (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="kg.m2" min="0" start="1"/>
    <Float64 name="J" valueReference="25" description="Motor inertia assumed by the law (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="kg.m2" min="0" start="1"/>
    <Float64 name="k" valueReference="26" description="Joint stiffness assumed by the law (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="N.m/rad" min="0" start="50"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="9" dependencies="0 1 2 3 4 5 6 7 8"/>
    <Output valueReference="10" dependencies="0 1 2 3 4 5 6 7 8"/>
    <Output valueReference="11" dependencies="0 1 2 3 4 5 6 7 8"/>
    <Output valueReference="12" dependencies="0 1 2 3 4 5 6 7 8"/>
    <Output valueReference="13" dependencies="0 1 2 3 4 5 6 7 8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
  </ModelStructure>
</fmiModelDescription>
