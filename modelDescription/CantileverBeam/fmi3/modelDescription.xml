<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="CantileverBeam"
  instantiationToken="{0b7d4f6e-3c2a-4e91-8f5d-6a1c9e2b7d30}"
  description="Clamped-free Euler-Bernoulli beam, the plant beside DynamicForceSensor: tip force and moment in, the strain at up to four gauges, the tip deflection and slope out. Each communication step is the exact solution of the N-mode modal model with each input held over the step (zero-order hold) or, given its first derivative (the FMI 2.0 twin's fmi2SetRealInputDerivatives), ramping at that rate (first-order hold), or with input.hold = 1 ramping from its previous value (first-order hold one step late), for any step size; it starts at the static equilibrium of its initial inputs. FMI 3.0 Co-Simulation: the same model as the FMI 2.0 CantileverBeam, with the gauges as arrays sized by the structural parameter gauges; FMI 3.0 has no input derivatives, so its first-order hold is input.hold = 1 (one step late)."
  generationTool="dynfts 0.1.0"
  variableNamingConvention="structured">

  <CoSimulation
    modelIdentifier="CantileverBeam"
    canHandleVariableCommunicationStepSize="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    providesDirectionalDerivatives="false"
    providesAdjointDerivatives="false"
    hasEventMode="false"
    providesIntermediateUpdate="false"
    maxOutputDerivativeOrder="0"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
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
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"
      description="Simulation time [s]"/>
    <Float64 name="beam.length" valueReference="1" causality="parameter" variability="fixed"
      initial="exact" start="0.2" unit="m" description="Beam length L [m], &gt; 0"/>
    <Float64 name="beam.EI" valueReference="2" causality="parameter" variability="fixed"
      initial="exact" start="2.6666666666666665" unit="N.m2" description="Bending stiffness EI [N m2], &gt; 0"/>
    <Float64 name="beam.massPerLength" valueReference="3" causality="parameter" variability="fixed"
      initial="exact" start="0.314" unit="kg/m" description="Mass per unit length m [kg/m], &gt; 0"/>
    <Float64 name="beam.damping" valueReference="4" causality="parameter" variability="fixed"
      initial="exact" start="5.205092280604698e-5" unit="N.m2.s" description="Structural damping xi of PDE (1) [N m2 s], &gt;= 0 (zeta_k = xi omega_k / EI; used with damping.model = 0)"/>
    <Float64 name="gauge.position" valueReference="5" causality="parameter" variability="fixed"
      initial="exact" start="0.1" unit="m" description="Gauge positions h [m] from the clamp, in (0, beam.length); one element per gauge, gauges of them (the start is gauge 1's; gauges 2 to 4 default to 0.15, 0.05 and 0.18 m with 0.001 m)">
      <Dimension valueReference="24"/>
    </Float64>
    <Float64 name="gauge.strainPerCurvature" valueReference="6" causality="parameter" variability="fixed"
      initial="exact" start="0.001" unit="m" description="Gauges' strain per curvature c [m] (its distance from the neutral axis; negative on the other surface), non-zero; one element per gauge, gauges of them (the start is gauge 1's; gauges 2 to 4 default to 0.15, 0.05 and 0.18 m with 0.001 m)">
      <Dimension valueReference="24"/>
    </Float64>
    <Int32 name="modes" valueReference="7" causality="parameter" variability="fixed"
      initial="exact" start="12" min="1" max="50" description="Number of modes N of the beam, 1 to 50 (the default 12 is a truth for the sensor's 3-mode model)"/>
    <Float64 name="strain" valueReference="9" causality="output" variability="continuous"
      initial="calculated" unit="1" description="Gauge strains [1] at the communication point, c phi''(h) summed over the modes; one element per gauge, gauges of them (the start is gauge 1's; gauges 2 to 4 default to 0.15, 0.05 and 0.18 m with 0.001 m)">
      <Dimension valueReference="24"/>
    </Float64>
    <Float64 name="force" valueReference="10" causality="input" variability="continuous"
      start="0" unit="N" description="Tip force F [N]: over each communication step held (zero-order hold), or or (input.hold = 1) ramping from its value at the previous communication point; a non-finite value holds the last finite one with a warning"/>
    <Int32 name="damping.model" valueReference="21" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" max="1" description="How the modes are damped: 0 = PDE (1)'s structural damping beam.damping, 1 = one ratio per mode damping.ratio[k] (modes beyond 12 take damping.ratio[12])"/>
    <UInt64 name="gauges" valueReference="24" causality="structuralParameter" variability="fixed"
      initial="exact" start="1" min="1" max="4" description="Number of strain gauges, 1 to 4: the length of the arrays gauge.position, gauge.strainPerCurvature and strain"/>
    <Float64 name="moment" valueReference="26" causality="input" variability="continuous"
      start="0" unit="N.m" description="Tip moment T [N m], work-conjugate to the tip slope, held over each communication step or ramping as force"/>
    <Float64 name="tipDeflection" valueReference="29" causality="output" variability="continuous"
      initial="calculated" unit="m" description="Tip deflection w(L) [m] at the communication point"/>
    <Float64 name="tipSlope" valueReference="30" causality="output" variability="continuous"
      initial="calculated" unit="1" description="Tip slope w'(L) [1] at the communication point"/>
    <Int32 name="input.hold" valueReference="31" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" max="1" description="How an input moves over a step the master gives no derivative for: 0 = held (zero-order hold), 1 = the straight line from its value at the previous communication point to the one set now (the first-order hold one step late: FMI 3.0 has no input derivatives)"/>
    <Float64 name="beam.clampRotationCompliance" valueReference="32" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" unit="rad/(N.m)" description="Clamp rotational compliance 1/k_r [rad/(N m)], &gt;= 0; 0 (the default) is a rigid clamp in rotation"/>
    <Float64 name="beam.clampTranslationCompliance" valueReference="33" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" unit="m/N" description="Clamp translational compliance 1/k_t [m/N], &gt;= 0; 0 (the default) is a rigid clamp in translation"/>
    <Float64 name="beam.tipMass" valueReference="34" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" unit="kg" description="Mass of a body at the tip M [kg], &gt;= 0; 0 (the default) is a free tip"/>
    <Float64 name="beam.tipInertia" valueReference="35" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" unit="kg.m2" description="Rotary inertia of the tip body about the beam's end J [kg m2], &gt;= 0 (default 0)"/>
    <Float64 name="damping.ratio" valueReference="400" causality="parameter" variability="fixed"
      initial="exact" start="0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005" unit="1" description="Damping ratio of each mode with damping.model = 1 [1], in [0, 1); element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="9"/>
    <Output valueReference="29"/>
    <Output valueReference="30"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
  </ModelStructure>

</fmiModelDescription>
