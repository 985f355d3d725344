<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="fig7a_positive_plant" guid="{5c51c7b8-f094-5d9d-a765-6713293a18c4}" description="fig7a_positive_plant: the nominal plant of fig7a_positive as an FMI 2.0 Co-Simulation FMU (u held over each step); spec sha256 26a4c1bfd3f233d904beaf2b0686b01552765853fbf54ecdce90177c0df61b00; hons-codegen 0.1.0; Fig. 7(a): both bounds of x_1 strictly positive (bounds chosen, not printed)" generationTool="hons-codegen 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="fig7a_positive_plant" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false" />
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001" />
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" description="the plant's input, held over the step" causality="input" variability="continuous">
      <Real start="0.0" />
    </ScalarVariable>
    <ScalarVariable name="x1" valueReference="2" description="state x_1 (its start value is x_1(0))" causality="output" variability="continuous" initial="exact">
      <Real start="0.4" />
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
