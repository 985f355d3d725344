<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="example1_sampled" instantiationToken="{1f8fbd57-fa3c-5e66-af54-e6dec62fb270}" description="example1_sampled: the constrained fixed-time fuzzy controller as an FMI 3.0 Co-Simulation FMU (u held over each step); spec sha256 84602b7b6136b5712d43f6f77ce522f037db550495b5d0f8dbf69ce5f23dd4dd; hons-codegen 0.1.0; Example 1 from rest, x(0) = 0: the sampled-data example" generationTool="hons-codegen 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="example1_sampled" canHandleVariableCommunicationStepSize="true" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="false" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" hasEventMode="false" />
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001" />
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="simulation time" />
    <Float64 name="x1" valueReference="1" description="measured state x_1" causality="input" variability="continuous" start="0.0" />
    <Float64 name="x2" valueReference="2" description="measured state x_2" causality="input" variability="continuous" start="0.0" />
    <Float64 name="u" valueReference="3" description="control input (59), held over the step" causality="output" variability="discrete" />
    <Float64 name="theta_1" valueReference="4" description="adaptive estimate Theta-hat_1" causality="output" variability="discrete" />
    <Float64 name="theta_2" valueReference="5" description="adaptive estimate Theta-hat_2" causality="output" variability="discrete" />
    <Int32 name="code" valueReference="6" description="return code of the last step (0: ok)" causality="output" variability="discrete" />
    <Int32 name="saturated" valueReference="7" description="1 when u is at the actuator limit" causality="output" variability="discrete" />
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" />
    <Output valueReference="4" />
    <Output valueReference="5" />
    <Output valueReference="6" />
    <Output valueReference="7" />
    <InitialUnknown valueReference="3" />
    <InitialUnknown valueReference="4" />
    <InitialUnknown valueReference="5" />
    <InitialUnknown valueReference="6" />
    <InitialUnknown valueReference="7" />
  </ModelStructure>
</fmiModelDescription>
