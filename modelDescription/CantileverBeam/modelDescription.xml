<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="CantileverBeam"
  guid="{0b7d4f6e-3c2a-4e91-8f5d-6a1c9e2b7d30}"
  description="Clamped-free Euler-Bernoulli beam, the plant beside DynamicForceSensor: tip force and moment in, the strain at up to four gauges, the tip deflection and slope out. Each communication step is the exact solution of the N-mode modal model with each input held over the step (zero-order hold) or, given its first derivative (fmi2SetRealInputDerivatives), ramping at that rate (first-order hold), or with input.hold = 1 ramping from its previous value (first-order hold one step late), for any step size; it starts at the static equilibrium of its initial inputs."
  generationTool="dynfts 0.1.0"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="CantileverBeam"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m2"><BaseUnit kg="1" m="3" s="-2"/></Unit>
    <Unit name="N.m2.s"><BaseUnit kg="1" m="3" s="-1"/></Unit>
    <Unit name="kg/m"><BaseUnit kg="1" m="-1"/></Unit>
    <Unit name="rad/(N.m)"><BaseUnit kg="-1" m="-2" s="2"/></Unit>
    <Unit name="m/N"><BaseUnit kg="-1" s="2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Initialisation and other events (with debug logging on)"/>
    <Category name="logStatusWarning" description="Warnings, e.g. a non-finite input"/>
    <Category name="logStatusError" description="Errors: the variable, its value and the valid range"/>
    <Category name="logStatusFatal" description="Fatal errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.0005"/>

  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="beam.length" valueReference="1" causality="parameter" variability="fixed" initial="exact"
      description="Beam length L [m], &gt; 0">
      <Real start="0.2" unit="m"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="beam.EI" valueReference="2" causality="parameter" variability="fixed" initial="exact"
      description="Bending stiffness EI [N m2], &gt; 0">
      <Real start="2.6666666666666665" unit="N.m2"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="beam.massPerLength" valueReference="3" causality="parameter" variability="fixed" initial="exact"
      description="Mass per unit length m [kg/m], &gt; 0">
      <Real start="0.314" unit="kg/m"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="beam.damping" valueReference="4" causality="parameter" variability="fixed" initial="exact"
      description="Structural damping xi of PDE (1) [N m2 s], &gt;= 0 (zeta_k = xi omega_k / EI; used with damping.model = 0)">
      <Real start="5.205092280604698e-5" unit="N.m2.s"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="gauge.position" valueReference="5" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 1: position h [m] from the clamp, in (0, beam.length)">
      <Real start="0.1" unit="m"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="gauge.strainPerCurvature" valueReference="6" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 1: strain per curvature c [m] (its distance from the neutral axis; negative on the other surface), non-zero">
      <Real start="0.001" unit="m"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="modes" valueReference="7" causality="parameter" variability="fixed" initial="exact"
      description="Number of modes N of the beam, 1 to 50 (the default 12 is a truth for the sensor's 3-mode model)">
      <Integer start="12" min="1" max="50"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="strain" valueReference="9" causality="output" variability="continuous" initial="calculated"
      description="Gauge 1: strain [1] at the communication point, c phi''(h) summed over the modes">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="force" valueReference="10" causality="input" variability="continuous"
      description="Tip force F [N]: over each communication step held (zero-order hold), or ramping at the rate set by fmi2SetRealInputDerivatives for that step, or (input.hold = 1) ramping from its value at the previous communication point; a non-finite value holds the last finite one with a warning">
      <Real start="0" unit="N"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="damping.model" valueReference="21" causality="parameter" variability="fixed" initial="exact"
      description="How the modes are damped: 0 = PDE (1)'s structural damping beam.damping, 1 = one ratio per mode damping.ratio[k] (modes beyond 12 take damping.ratio[12])">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="gauges" valueReference="24" causality="parameter" variability="fixed" initial="exact"
      description="Number of strain gauges, 1 to 4: gauge 1 is strain, gauge.position and gauge.strainPerCurvature; gauge k = 2..4 is gaugeK.strain, gaugeK.position and gaugeK.strainPerCurvature">
      <Integer start="1" min="1" max="4"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="moment" valueReference="26" causality="input" variability="continuous"
      description="Tip moment T [N m], work-conjugate to the tip slope, held over each communication step or ramping as force">
      <Real start="0" unit="N.m"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="tipDeflection" valueReference="29" causality="output" variability="continuous" initial="calculated"
      description="Tip deflection w(L) [m] at the communication point">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="tipSlope" valueReference="30" causality="output" variability="continuous" initial="calculated"
      description="Tip slope w'(L) [1] at the communication point">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="input.hold" valueReference="31" causality="parameter" variability="fixed" initial="exact"
      description="How an input moves over a step the master gives no derivative for: 0 = held (zero-order hold), 1 = the straight line from its value at the previous communication point to the one set now (the first-order hold one step late, for masters that cannot send input derivatives); a derivative from fmi2SetRealInputDerivatives takes precedence">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="beam.clampRotationCompliance" valueReference="32" causality="parameter" variability="fixed" initial="exact"
      description="Clamp rotational compliance 1/k_r [rad/(N m)], &gt;= 0; 0 (the default) is a rigid clamp in rotation">
      <Real start="0" unit="rad/(N.m)" min="0"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="beam.clampTranslationCompliance" valueReference="33" causality="parameter" variability="fixed" initial="exact"
      description="Clamp translational compliance 1/k_t [m/N], &gt;= 0; 0 (the default) is a rigid clamp in translation">
      <Real start="0" unit="m/N" min="0"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="beam.tipMass" valueReference="34" causality="parameter" variability="fixed" initial="exact"
      description="Mass of a body at the tip M [kg], &gt;= 0; 0 (the default) is a free tip">
      <Real start="0" unit="kg" min="0"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="beam.tipInertia" valueReference="35" causality="parameter" variability="fixed" initial="exact"
      description="Rotary inertia of the tip body about the beam's end J [kg m2], &gt;= 0 (default 0)">
      <Real start="0" unit="kg.m2" min="0"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="damping.ratio[1]" valueReference="400" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 1 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="damping.ratio[2]" valueReference="401" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 2 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="damping.ratio[3]" valueReference="402" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 3 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="damping.ratio[4]" valueReference="403" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 4 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="damping.ratio[5]" valueReference="404" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 5 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="damping.ratio[6]" valueReference="405" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 6 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="damping.ratio[7]" valueReference="406" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 7 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="damping.ratio[8]" valueReference="407" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 8 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="damping.ratio[9]" valueReference="408" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 9 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="damping.ratio[10]" valueReference="409" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 10 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="damping.ratio[11]" valueReference="410" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 11 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="damping.ratio[12]" valueReference="411" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 12 with damping.model = 1 [1], in [0, 1) (also modes 13 to 50)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="gauge2.position" valueReference="900" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 2: position h2 [m] from the clamp, in (0, beam.length) (used with gauges &gt;= 2)">
      <Real start="0.15" unit="m"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="gauge2.strainPerCurvature" valueReference="901" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 2: strain per curvature c2 [m], non-zero (used with gauges &gt;= 2)">
      <Real start="0.001" unit="m"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="gauge2.strain" valueReference="902" causality="output" variability="continuous" initial="calculated"
      description="Gauge 2: strain [1] at the communication point (0 with gauges &lt; 2)">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="gauge3.position" valueReference="910" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 3: position h3 [m] from the clamp, in (0, beam.length) (used with gauges &gt;= 3)">
      <Real start="0.05" unit="m"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="gauge3.strainPerCurvature" valueReference="911" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 3: strain per curvature c3 [m], non-zero (used with gauges &gt;= 3)">
      <Real start="0.001" unit="m"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="gauge3.strain" valueReference="912" causality="output" variability="continuous" initial="calculated"
      description="Gauge 3: strain [1] at the communication point (0 with gauges &lt; 3)">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="gauge4.position" valueReference="920" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 4: position h4 [m] from the clamp, in (0, beam.length) (used with gauges &gt;= 4)">
      <Real start="0.18" unit="m"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="gauge4.strainPerCurvature" valueReference="921" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 4: strain per curvature c4 [m], non-zero (used with gauges &gt;= 4)">
      <Real start="0.001" unit="m"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="gauge4.strain" valueReference="922" causality="output" variability="continuous" initial="calculated"
      description="Gauge 4: strain [1] at the communication point (0 with gauges &lt; 4)">
      <Real unit="1"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="40" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="34"/>
      <Unknown index="37"/>
      <Unknown index="40"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
