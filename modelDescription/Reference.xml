<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Reference" guid="{1661dad8-8e5f-67fd-7105-2c76cd2153f5}" description="Reference trajectory for the link angle with exact derivatives up to the fourth" author="The flexjoint-fmu authors" version="0.1.0" copyright="Copyright (c) 2026 The flexjoint-fmu authors" license="MIT" generationTool="flexjoint-fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Reference" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="Reference" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
  <LogCategories>
    <Category name="logStatusError" description="Calls refused or failed with fmi2Error or fmi2Fatal, with the reason"/>
    <Category name="logStatusWarning" description="Calls that succeeded with fmi2Warning, with the reason"/>
    <Category name="logStatusDiscard" description="Steps discarded with fmi2Discard, with the reason"/>
    <Category name="logCalls" description="Every FMI function call and the state it was made in (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.001"/>
  <ModelVariables>
    <!-- Index 1 -->
    <ScalarVariable name="xd" valueReference="0" description="Desired link angle xd(t)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- Index 2 -->
    <ScalarVariable name="dxd" valueReference="1" description="xd&apos;(t), exact" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- Index 3 -->
    <ScalarVariable name="d2xd" valueReference="2" description="xd&apos;&apos;(t), exact" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <!-- Index 4 -->
    <ScalarVariable name="d3xd" valueReference="3" description="xd&apos;&apos;&apos;(t), exact" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s3"/>
    </ScalarVariable>
    <!-- Index 5 -->
    <ScalarVariable name="d4xd" valueReference="4" description="xd&apos;&apos;&apos;&apos;(t), exact" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s4"/>
    </ScalarVariable>
    <!-- Index 6 -->
    <ScalarVariable name="shape" valueReference="5" description="0 = constant (value); 1 = sine (offset + amplitude sin(omega t + phase)); 2 = point-to-point (start to end from start_time over duration, smooth up to the 4th derivative)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="1"/>
    </ScalarVariable>
    <!-- Index 7 -->
    <ScalarVariable name="value" valueReference="6" description="Constant reference (shape 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 8 -->
    <ScalarVariable name="amplitude" valueReference="7" description="Sine amplitude (shape 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" start="1"/>
    </ScalarVariable>
    <!-- Index 9 -->
    <ScalarVariable name="omega" valueReference="8" description="Sine angular frequency (shape 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad/s" start="0.5"/>
    </ScalarVariable>
    <!-- Index 10 -->
    <ScalarVariable name="phase" valueReference="9" description="Sine phase at t = 0 (shape 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- Index 11 -->
    <ScalarVariable name="offset" valueReference="10" description="Sine offset (shape 1)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 12 -->
    <ScalarVariable name="start" valueReference="11" description="Angle before the move (shape 2)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- Index 13 -->
    <ScalarVariable name="end" valueReference="12" description="Angle after the move (shape 2)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" start="1"/>
    </ScalarVariable>
    <!-- Index 14 -->
    <ScalarVariable name="start_time" valueReference="13" description="Time the move starts (shape 2)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- Index 15 -->
    <ScalarVariable name="duration" valueReference="14" description="Duration of the move (shape 2) (valid: &gt; 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" min="0" start="2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
