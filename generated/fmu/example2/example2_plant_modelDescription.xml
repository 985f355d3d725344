<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="example2_plant" guid="{497d9276-252c-5255-9b8c-f14217a3a258}" description="example2_plant: the nominal plant of example2 as an FMI 2.0 Co-Simulation FMU (u held over each step); spec sha256 e8cc7aff99bfe574a6510aa60505dd6dccb081b072dcc7c14cadb9d33732b83a; hons-codegen 0.1.0; Paper Example 2 (80) with x1' = x2^3 (printed x1^3 read as a typo)" generationTool="hons-codegen 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="example2_plant" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false" />
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001" />
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" description="the plant's input, held over the step" causality="input" variability="continuous">
      <Real start="0.0" />
    </ScalarVariable>
    <ScalarVariable name="x1" valueReference="2" description="state x_1 (its start value is x_1(0))" causality="output" variability="continuous" initial="exact">
      <Real start="0.75" />
    </ScalarVariable>
    <ScalarVariable name="x2" valueReference="3" description="state x_2 (its start value is x_2(0))" causality="output" variability="continuous" initial="exact">
      <Real start="-0.1" />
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
