<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="fig2_nmf21_plant" guid="{4c5ac7a3-daf9-570a-9a8d-a72dce6e6661}" description="fig2_nmf21_plant: the nominal plant of fig2_nmf21 as an FMI 2.0 Co-Simulation FMU (u held over each step); spec sha256 a2348f9c218986c4117015be65f977d6622e190c300b075da0ddac542bfe733d; hons-codegen 0.1.0; Figs 2-3: Example 1 with the NMF (21) of [31] inside this paper's law" generationTool="hons-codegen 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="fig2_nmf21_plant" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false" />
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
