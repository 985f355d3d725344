<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="fig7a_positive" guid="{aa9d0d5e-0cbd-5c29-94d7-6ff52c4e76ab}" description="fig7a_positive: the constrained fixed-time fuzzy controller as an FMI 2.0 Co-Simulation FMU (u held over each step); spec sha256 26a4c1bfd3f233d904beaf2b0686b01552765853fbf54ecdce90177c0df61b00; hons-codegen 0.1.0; Fig. 7(a): both bounds of x_1 strictly positive (bounds chosen, not printed)" generationTool="hons-codegen 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="fig7a_positive" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false" />
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001" />
  <ModelVariables>
    <ScalarVariable name="x1" valueReference="1" description="measured state x_1" causality="input" variability="continuous">
      <Real start="0.4" />
    </ScalarVariable>
    <ScalarVariable name="x2" valueReference="2" description="measured state x_2" causality="input" variability="continuous">
      <Real start="-0.1" />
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
