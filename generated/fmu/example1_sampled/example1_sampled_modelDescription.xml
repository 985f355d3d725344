<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="example1_sampled" guid="{004c32c4-dcd9-56a9-be81-3bb6d6eccc6e}" description="example1_sampled: the constrained fixed-time fuzzy controller as an FMI 2.0 Co-Simulation FMU (u held over each step); spec sha256 84602b7b6136b5712d43f6f77ce522f037db550495b5d0f8dbf69ce5f23dd4dd; hons-codegen 0.1.0; Example 1 from rest, x(0) = 0: the sampled-data example" generationTool="hons-codegen 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="example1_sampled" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false" />
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001" />
  <ModelVariables>
    <ScalarVariable name="x1" valueReference="1" description="measured state x_1" causality="input" variability="continuous">
      <Real start="0.0" />
    </ScalarVariable>
    <ScalarVariable name="x2" valueReference="2" description="measured state x_2" causality="input" variability="continuous">
      <Real start="0.0" />
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="3" description="control input (59), held over the step" causality="output" variability="discrete">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="theta_1" valueReference="4" description="adaptive estimate Theta-hat_1" causality="output" variability="discrete">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="theta_2" valueReference="5" description="adaptive estimate Theta-hat_2" causality="output" variability="discrete">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="code" valueReference="6" description="return code of the last step (0: ok)" causality="output" variability="discrete">
      <Integer />
    </ScalarVariable>
    <ScalarVariable name="saturated" valueReference="7" description="1 when u is at the actuator limit" causality="output" variability="discrete">
      <Integer />
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" />
      <Unknown index="4" />
      <Unknown index="5" />
      <Unknown index="6" />
      <Unknown index="7" />
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" />
      <Unknown index="4" />
      <Unknown index="5" />
      <Unknown index="6" />
      <Unknown index="7" />
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
