<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="fig5_case6" guid="{8f67a298-550c-5fb9-84c4-a39bc0080abb}" description="fig5_case6: the constrained fixed-time fuzzy controller as an FMI 2.0 Co-Simulation FMU (u held over each step); spec sha256 9d492996b6a6cc00b0ac5de2a758f6b2c74f370547e1f924a48e4bffb03a9034; hons-codegen 0.1.0; Figs 5-6 (case 6), L_2 lowered by 0.4 so the reference is viable" generationTool="hons-codegen 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="fig5_case6" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false" />
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001" />
  <ModelVariables>
    <ScalarVariable name="x1" valueReference="1" description="measured state x_1" causality="input" variability="continuous">
      <Real start="0.1" />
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
