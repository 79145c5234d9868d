<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Reference" instantiationToken="{c03b1f44-b78c-760a-7600-7afbe74d060f}" description="Reference trajectory for the link angle with exact derivatives up to the fourth" author="The flexjoint-fmu authors" version="0.1.0" copyright="Copyright (c) 2026 The flexjoint-fmu authors" license="MIT" generationTool="flexjoint-fmu 0.1.0">
  <ModelExchange modelIdentifier="Reference" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="Reference" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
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
    <Float64Type name="rad" unit="rad"/>
    <Float64Type name="rad in deg" unit="rad" displayUnit="deg"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="rad/s3" unit="rad/s3"/>
    <Float64Type name="rad/s4" unit="rad/s4"/>
    <Float64Type name="s" unit="s"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls refused or failed with fmi3Error or fmi3Fatal, with the reason"/>
    <Category name="logStatusWarning" description="Calls that succeeded with fmi3Warning, with the reason"/>
    <Category name="logStatusDiscard" description="Steps discarded with fmi3Discard, with the reason"/>
    <Category name="logCalls" description="Every FMI function call and the state it was made in (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="15" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="xd" valueReference="0" description="Desired link angle xd(t)" causality="output" variability="continuous" initial="calculated" declaredType="rad in deg"/>
    <Float64 name="dxd" valueReference="1" description="xd&apos;(t), exact" causality="output" variability="continuous" initial="calculated" declaredType="rad/s"/>
    <Float64 name="d2xd" valueReference="2" description="xd&apos;&apos;(t), exact" causality="output" variability="continuous" initial="calculated" declaredType="rad/s2"/>
    <Float64 name="d3xd" valueReference="3" description="xd&apos;&apos;&apos;(t), exact" causality="output" variability="continuous" initial="calculated" declaredType="rad/s3"/>
    <Float64 name="d4xd" valueReference="4" description="xd&apos;&apos;&apos;&apos;(t), exact" causality="output" variability="continuous" initial="calculated" declaredType="rad/s4"/>
    <Int32 name="shape" valueReference="5" description="0 = constant (value); 1 = sine (offset + amplitude sin(omega t + phase)); 2 = point-to-point (start to end from start_time over duration, smooth up to the 4th derivative)" causality="parameter" variability="fixed" initial="exact" min="0" max="2" start="1"/>
    <Float64 name="value" valueReference="6" description="Constant reference (shape 0)" causality="parameter" variability="tunable" initial="exact" declaredType="rad in deg" start="0"/>
    <Float64 name="amplitude" valueReference="7" description="Sine amplitude (shape 1)" causality="parameter" variability="tunable" initial="exact" declaredType="rad in deg" start="1"/>
    <Float64 name="omega" valueReference="8" description="Sine angular frequency (shape 1)" causality="parameter" variability="tunable" initial="exact" declaredType="rad/s" start="0.5"/>
    <Float64 name="phase" valueReference="9" description="Sine phase at t = 0 (shape 1)" causality="parameter" variability="tunable" initial="exact" declaredType="rad" start="0"/>
    <Float64 name="offset" valueReference="10" description="Sine offset (shape 1)" causality="parameter" variability="tunable" initial="exact" declaredType="rad in deg" start="0"/>
    <Float64 name="start" valueReference="11" description="Angle before the move (shape 2)" causality="parameter" variability="tunable" initial="exact" declaredType="rad in deg" start="0"/>
    <Float64 name="end" valueReference="12" description="Angle after the move (shape 2)" causality="parameter" variability="tunable" initial="exact" declaredType="rad in deg" start="1"/>
    <Float64 name="start_time" valueReference="13" description="Time the move starts (shape 2)" causality="parameter" variability="tunable" initial="exact" declaredType="s" start="0"/>
    <Float64 name="duration" valueReference="14" description="Duration of the move (shape 2) (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact" declaredType="s" min="0" start="2"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <InitialUnknown valueReference="0"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
  </ModelStructure>
</fmiModelDescription>
