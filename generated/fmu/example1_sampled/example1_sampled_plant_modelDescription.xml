<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="example1_sampled_plant" guid="{72c63fcb-ea7b-5371-87fa-1f71585a4ffb}" description="example1_sampled_plant: the nominal plant of example1_sampled as an FMI 2.0 Co-Simulation FMU (u held over each step); spec sha256 84602b7b6136b5712d43f6f77ce522f037db550495b5d0f8dbf69ce5f23dd4dd; hons-codegen 0.1.0; Example 1 from rest, x(0) = 0: the sampled-data example" generationTool="hons-codegen 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="example1_sampled_plant" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false" />
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001" />
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" description="the plant's input, held over the step" causality="input" variability="continuous">
      <Real start="0.0" />
    </ScalarVariable>
    <ScalarVariable name="x1" valueReference="2" description="state x_1 (its start value is x_1(0))" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" />
    </ScalarVariable>
    <ScalarVariable name="x2" valueReference="3" description="state x_2 (its start value is x_2(0))" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" />
    </ScalarVariable>
    <ScalarVariable name="disturbance" valueReference="4" description="scale of deployment.disturbance added to dx_n/dt (0: the nominal plant)" causality="parameter" variability="fixed">
      <Real start="0.0" />
    </ScalarVariable>
    <ScalarVariable name="h_max" valueReference="5" description="largest internal RK4 step, s" causality="parameter" variability="fixed">
      <Real start="0.001" />
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" />
      <Unknown index="3" />
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
