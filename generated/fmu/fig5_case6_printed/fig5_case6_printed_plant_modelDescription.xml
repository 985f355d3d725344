<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="fig5_case6_printed_plant" guid="{5212b4a7-b8cb-55a6-af64-5e2a95666e87}" description="fig5_case6_printed_plant: the nominal plant of fig5_case6_printed as an FMI 2.0 Co-Simulation FMU (u held over each step); spec sha256 221e4cf792c3cc2c003b8e88d5507507d8ab3b93015298fa548598a519fbe4f1; hons-codegen 0.1.0; Figs 5-6 setup as printed (case 6): not viable, x_2 reaches L_2" generationTool="hons-codegen 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="fig5_case6_printed_plant" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false" />
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001" />
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" description="the plant's input, held over the step" causality="input" variability="continuous">
      <Real start="0.0" />
    </ScalarVariable>
    <ScalarVariable name="x1" valueReference="2" description="state x_1 (its start value is x_1(0))" causality="output" variability="continuous" initial="exact">
      <Real start="0.1" />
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
