<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="DynamicForceSensor"
  instantiationToken="{5f3c8a2e-9b1d-4e67-a0c4-d7f1e2b3c4a5}"
  description="Dynamic force sensor: estimates the tip force of a clamped-free beam from one strain gauge by inverting its truncated modal model with the regularised backward-Euler scheme, eq. (12) of Dynamic Force/Torque Sensors: Theory and Experiments. The force output after fmi3DoStep(t_j, h) is the estimate for the strain sample taken at t_j (one-step delay). FMI 3.0 Co-Simulation: the same model as the FMI 2.0 DynamicForceSensor, with the gauges as arrays sized by the structural parameter gauges."
  generationTool="dynfts 0.1.0"
  variableNamingConvention="structured">

  <CoSimulation
    modelIdentifier="DynamicForceSensor"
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
    <Unit name="N.m2"><BaseUnit kg="1" m="3" s="-2"/></Unit>
    <Unit name="N.m2.s"><BaseUnit kg="1" m="3" s="-1"/></Unit>
    <Unit name="kg/m"><BaseUnit kg="1" m="-1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="N/s"><BaseUnit kg="1" m="1" s="-3"/></Unit>
    <Unit name="1/N"><BaseUnit kg="-1" m="-1" s="2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/s"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="rad/(N.m)"><BaseUnit kg="-1" m="-2" s="2"/></Unit>
    <Unit name="m/N"><BaseUnit kg="-1" s="2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="1/(N.m)"><BaseUnit kg="-1" m="-2" s="2"/></Unit>
    <Unit name="1/m"><BaseUnit m="-1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Initialisation and other events (with debug logging on)"/>
    <Category name="logStatusWarning" description="Warnings, e.g. a non-finite strain sample"/>
    <Category name="logStatusError" description="Errors: the variable, its value and the valid range"/>
    <Category name="logStatusFatal" description="Fatal errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="0.1" stepSize="0.0005"/>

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
      initial="exact" start="5.205092280604698e-5" unit="N.m2.s" description="Structural damping xi of PDE (1) [N m2 s], &gt;= 0 (zeta_k = xi omega_k / EI; the default gives 0.5 % on mode 1)"/>
    <Float64 name="gauge.position" valueReference="5" causality="parameter" variability="fixed"
      initial="exact" start="0.1" unit="m" description="Gauge positions h [m] from the clamp, in (0, beam.length); must be minimum phase for modes with eq. (12) (estimator = 0), not with the Kalman filter; one element per gauge, gauges of them (the start is gauge 1's; gauges 2 to 4 default to 0.15, 0.05 and 0.18 m with 0.001 m)">
      <Dimension valueReference="24"/>
    </Float64>
    <Float64 name="gauge.strainPerCurvature" valueReference="6" causality="parameter" variability="fixed"
      initial="exact" start="0.001" unit="m" description="Gauges' distances from the neutral axis c [m]: strain = c * curvature, &gt; 0; one element per gauge, gauges of them (the start is gauge 1's; gauges 2 to 4 default to 0.15, 0.05 and 0.18 m with 0.001 m)">
      <Dimension valueReference="24"/>
    </Float64>
    <Int32 name="modes" valueReference="7" causality="parameter" variability="fixed"
      initial="exact" start="3" min="1" max="12" description="Number of modes N of the inverse model, 1 to 12"/>
    <Float64 name="alpha" valueReference="8" causality="parameter" variability="tunable"
      initial="exact" start="0.5" min="0.5" unit="1" description="Regularisation alpha of eq. (12) (estimator = 0), &gt;= 0.5 (0.5 is backward Euler; larger low-passes the estimate)"/>
    <Float64 name="strain" valueReference="9" causality="input" variability="continuous"
      start="0" unit="1" description="Gauge strain samples [1] at the start of the step; a non-finite sample is skipped with a warning; one element per gauge, gauges of them (the start is gauge 1's; gauges 2 to 4 default to 0.15, 0.05 and 0.18 m with 0.001 m)">
      <Dimension valueReference="24"/>
    </Float64>
    <Float64 name="force" valueReference="10" causality="output" variability="continuous"
      initial="calculated" unit="N" description="Dynamic tip-force estimate [N]. After fmi3DoStep(t_j, h) it is the estimate for the strain sample taken at t_j, computed from the samples up to and including t_j (one-step delay)"/>
    <Float64 name="forceQuasiStatic" valueReference="11" causality="output" variability="continuous"
      initial="calculated" unit="N" description="Quasi-static estimate strain EI / (c (L - h)) [N] of the same sample, for comparison"/>
    <Float64 name="design.sigmaMin" valueReference="12" causality="calculatedParameter" variability="fixed"
      initial="calculated" description="Smallest singular value of the invertibility matrix M(h) for this gauge position and N"/>
    <Boolean name="design.minimumPhase" valueReference="13" causality="calculatedParameter" variability="fixed"
      initial="calculated" description="Whether every transmission zero of G(s) is in the open left half-plane (always true with eq. (12), which refuses other gauge positions; the Kalman filter runs at any)"/>
    <Float64 name="design.firstNaturalFrequency" valueReference="14" causality="calculatedParameter" variability="fixed"
      initial="calculated" unit="Hz" description="First natural frequency of the beam [Hz]"/>
    <Boolean name="alphaAuto" valueReference="15" causality="parameter" variability="fixed"
      initial="exact" start="false" description="Choose eq. (12)'s alpha automatically from the data (estimator = 0; refused with the Kalman filter): every 512 samples, the alpha of least predicted force error (propagated gauge noise plus smoothing and discretisation bias) over the last 4096 samples, on the grid 0.5 sqrt(2)^k, k = 0..15 (with several gauges or the moment: the least sum of each load's predicted error relative to its power, over the grid points where eq. (12) is stable); alpha is the value used until the first choice (after 1024 samples)"/>
    <Float64 name="gauge.noiseStd" valueReference="16" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" unit="1" description="Gauge noise standard deviation [1] (strain), &gt;= 0: the Kalman filter's measurement noise (0: each gauge's strain under a 2.5 mN tip force, 9.4e-8 on the default steel strip, about a foil gauge through a 16-bit bridge amplifier) and alphaAuto's (0: estimated from the data, the A/D step or the spectral floor)"/>
    <Int32 name="estimator" valueReference="17" causality="parameter" variability="fixed"
      initial="exact" start="1" min="0" max="1" description="Force estimator: 1 (the default) = the augmented Kalman filter on the exactly sampled modal model (random-walk force, static correction of the truncated modes, so a held load reads exactly from the first output; gauge.noiseStd and kalman.forceRateStd tune it), whose estimate is kalman.lag samples late; 0 = eq. (12) of the seed (regularised backward Euler at alpha, which alpha and alphaAuto tune; a held load reads the N modes' static gain)"/>
    <Float64 name="kalman.forceRateStd" valueReference="18" causality="parameter" variability="fixed"
      initial="exact" start="1500" min="0" unit="N/s" description="Kalman: standard deviation of the force's rate of change [N/s] (the random walk steps by this times the sampling period); &gt; 0 with estimator = 1, where 0 is refused at fmi3ExitInitializationMode (FMI's min is inclusive, so the declared min is 0, which the other estimators accept); dynfts simulate --estimator kalman --json reports a maximum-likelihood value for a record"/>
    <Int32 name="kalman.lag" valueReference="19" causality="parameter" variability="fixed"
      initial="exact" start="1" min="1" max="64" description="Kalman: delay of the estimate [samples], 1..64; above 1 a fixed-lag smoother"/>
    <Int32 name="estimator.delaySamples" valueReference="20" causality="calculatedParameter" variability="fixed"
      initial="calculated" description="Samples by which force lags the seed's timing: 0 for eq. (12), kalman.lag for the Kalman filter (after fmi3DoStep(t_j, h), force estimates the sample at t_j minus this many periods)"/>
    <Int32 name="damping.model" valueReference="21" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" max="1" description="How the beam's modes are damped: 0 = PDE (1)'s structural damping beam.damping, 1 = one ratio per mode damping.ratio[k] (k &lt;= modes)"/>
    <Int32 name="model.kind" valueReference="22" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" max="1" description="The model inverted: 0 = the beam (beam.*, gauge.*), 1 = the experimental modal model modal.* (its first modes entries; with gauges &gt;= 2 also gaugeK.modal.*, with loads = 2 also modal.momentStaticGain and modal.slopePerDeflection; the gauges' positions for the record only)"/>
    <Float64 name="modal.staticResidual" valueReference="23" causality="parameter" variability="fixed"
      initial="exact" start="-1.2817263169341377e-6" unit="1/N" description="Experimental model: static strain per newton at the tip of the modes beyond modes [1/N] (the default is the steel beam's 3-mode residual)"/>
    <UInt64 name="gauges" valueReference="24" causality="structuralParameter" variability="fixed"
      initial="exact" start="1" min="1" max="4" description="Number of strain gauges p, 1 to 4: the length of the arrays gauge.position, gauge.strainPerCurvature and strain"/>
    <Int32 name="loads" valueReference="25" causality="parameter" variability="fixed"
      initial="exact" start="1" min="1" max="2" description="The tip loads estimated: 1 = the force; 2 = the force and the moment (needs gauges &gt;= 2)"/>
    <Float64 name="moment" valueReference="26" causality="output" variability="continuous"
      unit="N.m" description="Estimated tip moment T [N m] (0 with loads = 1); timing as force"/>
    <Float64 name="momentQuasiStatic" valueReference="27" causality="output" variability="continuous"
      unit="N.m" description="Quasi-static tip moment [N m] from the least-squares static relation (0 with loads = 1)"/>
    <Float64 name="kalman.momentRateStd" valueReference="28" causality="parameter" variability="fixed"
      initial="exact" start="10.0" min="0" unit="N.m/s" description="Kalman with loads = 2: moment-rate standard deviation [N m/s], &gt; 0"/>
    <Float64 name="forceStd" valueReference="29" causality="output" variability="continuous"
      unit="N" description="Standard deviation of force [N] with the Kalman filter: its steady-state posterior under its own model (white gauge noise, a random-walk force), which leaves out model error and the parameters' uncertainty; 0 where none is known: with eq. (12), and until the filter is built at the second step (the first re-takes the sample of initialisation; the sampling period is known from the second)"/>
    <Float64 name="momentStd" valueReference="30" causality="output" variability="continuous"
      unit="N.m" description="Standard deviation of moment [N m] with the Kalman filter and loads = 2, as forceStd (0 with loads = 1)"/>
    <Float64 name="beam.clampRotationCompliance" valueReference="32" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" unit="rad/(N.m)" description="Clamp rotational compliance 1/k_r [rad/(N m)], &gt;= 0; 0 (the default) is a rigid clamp in rotation (identify's grey-box ends: clampRotationCompliance)"/>
    <Float64 name="beam.clampTranslationCompliance" valueReference="33" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" unit="m/N" description="Clamp translational compliance 1/k_t [m/N], &gt;= 0; 0 (the default) is a rigid clamp in translation"/>
    <Float64 name="beam.tipMass" valueReference="34" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" unit="kg" description="Mass of a body at the tip M [kg], &gt;= 0; 0 (the default) is a free tip"/>
    <Float64 name="beam.tipInertia" valueReference="35" causality="parameter" variability="fixed"
      initial="exact" start="0" min="0" unit="kg.m2" description="Rotary inertia of the tip body about the beam's end J [kg m2], &gt;= 0 (default 0)"/>
    <Float64 name="estimator.q" valueReference="100" causality="local" variability="continuous"
      initial="calculated" description="Estimator modal displacement of each mode [kg^1/2 m] (mass-normalised modes); 0 beyond modes; element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
    <Float64 name="estimator.qdot" valueReference="200" causality="local" variability="continuous"
      initial="calculated" description="Estimator modal velocity of each mode [kg^1/2 m/s] (mass-normalised modes); 0 beyond modes; element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
    <Float64 name="alphaActive" valueReference="300" causality="local" variability="continuous"
      initial="calculated" unit="1" description="The alpha of the next step [1]: alpha from the moment it is set, or the automatic choice with alphaAuto (before it runs, the grid point nearest alpha); 0 with the Kalman filter"/>
    <Float64 name="damping.ratio" valueReference="400" causality="parameter" variability="fixed"
      initial="exact" start="0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005 0.005" unit="1" description="Damping ratio of each mode with damping.model = 1 [1], in [0, 1); element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
    <Float64 name="modal.frequency" valueReference="500" causality="parameter" variability="fixed"
      initial="exact" start="40.7690352733844 255.495182822171 715.3939100408193 1401.8865402307624 2317.41889918748 3461.8225586601643 4835.107576955993 6437.273399501763 8268.32005544529 10328.24754330303 12617.055863148771 15134.7450149789" unit="Hz" description="Experimental model: natural frequency of each mode [Hz], &gt; 0 and increasing (default: the steel beam's); element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
    <Float64 name="modal.dampingRatio" valueReference="600" causality="parameter" variability="fixed"
      initial="exact" start="0.005 0.03133446512885333 0.08773740968404224 0.17193030578601504 0.2842131146405101 0.42456517985356595 0.5929877349970724 0.7894807120570085 0.99 0.99 0.99 0.99" unit="1" description="Experimental model: damping ratio of each mode [1], in [0, 1) (default: the steel beam's); element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
    <Float64 name="modal.staticGain" valueReference="700" causality="parameter" variability="fixed"
      initial="exact" start="2.8969423077348284e-5 9.716573172957664e-6 9.573006662819083e-8 -1.7546090266577175e-6 1.2780533024589647e-9 7.105279219380002e-7 2.647107903824328e-11 -3.821061121933208e-7 6.689353615603232e-13 2.381547790515901e-7 1.8943797801399692e-14 -1.625215032847131e-7" unit="1/N" description="Experimental model: static strain per newton at the tip of each mode at the gauge [1/N] (default: the steel beam's); element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
    <Float64 name="gauge2.modal.staticGain" valueReference="930" causality="parameter" variability="fixed"
      initial="exact" start="8.300800843383001e-6 5.680990091503934e-6 3.522848820583209e-6 1.7001200154977927e-6 4.281009843694518e-7 -2.652242690841893e-7 -4.678149895622459e-7 -3.522727764880377e-7 -1.13578271831862e-7 9.12347049913331e-8 1.8014838795027415e-7 1.5016402500793808e-7" unit="1/N" description="Experimental model, gauge 2 (gauges &gt;= 2): static strain per newton at the tip of each mode [1/N] (default: the steel beam's at gauge 2's default position); element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
    <Float64 name="gauge2.modal.staticResidual" valueReference="942" causality="parameter" variability="fixed"
      initial="exact" start="1.2453602445298608e-6" unit="1/N" description="Experimental model, gauge 2: static strain per newton at the tip of the modes beyond modes [1/N] (default: the steel beam's 3-mode residual at gauge 2's default position)"/>
    <Float64 name="gauge3.modal.staticGain" valueReference="950" causality="parameter" variability="fixed"
      initial="exact" start="5.612153993131839e-5 1.8378043253228849e-6 -2.8272830486735525e-6 1.5419634543244407e-6 -3.8426385170190277e-7 -2.785902793976471e-7 4.721791348382801e-7 -3.537672561091483e-7 1.1410877086476428e-7 9.104107157191542e-8 -1.8007611845657133e-7 1.501365559474863e-7" unit="1/N" description="Experimental model, gauge 3 (gauges &gt;= 3): static strain per newton at the tip of each mode [1/N] (default: the steel beam's at gauge 3's default position); element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
    <Float64 name="gauge3.modal.staticResidual" valueReference="962" causality="parameter" variability="fixed"
      initial="exact" start="1.117938792032288e-6" unit="1/N" description="Experimental model, gauge 3: static strain per newton at the tip of the modes beyond modes [1/N] (default: the steel beam's 3-mode residual at gauge 3's default position)"/>
    <Float64 name="gauge4.modal.staticGain" valueReference="970" causality="parameter" variability="fixed"
      initial="exact" start="1.4311797754615283e-6 1.2611495644452699e-6 1.1089750346832635e-6 9.553399094434205e-7 8.064361046560555e-7 6.64089553696841e-7 5.30501424792317e-7 4.0771476420698294e-7 2.97489812050432e-7 2.0118630500481372e-7 1.196811398352999e-7 5.3321915975671254e-8" unit="1/N" description="Experimental model, gauge 4 (gauges &gt;= 4): static strain per newton at the tip of each mode [1/N] (default: the steel beam's at gauge 4's default position); element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
    <Float64 name="gauge4.modal.staticResidual" valueReference="982" causality="parameter" variability="fixed"
      initial="exact" start="3.6986956254099453e-6" unit="1/N" description="Experimental model, gauge 4: static strain per newton at the tip of the modes beyond modes [1/N] (default: the steel beam's 3-mode residual at gauge 4's default position)"/>
    <Float64 name="modal.momentStaticGain" valueReference="990" causality="parameter" variability="fixed"
      initial="exact" start="0.000375" unit="1/(N.m)" description="Experimental model with loads = 2: each gauge's static strain per newton metre of tip moment [1/(N.m)], non-zero (a static moment calibration; default: the steel beam's, the same at every gauge); one element per gauge, gauges of them">
      <Dimension valueReference="24"/>
    </Float64>
    <Float64 name="modal.slopePerDeflection" valueReference="1000" causality="parameter" variability="fixed"
      initial="exact" start="6.882527423362676 23.903892051058158 39.24333023244751 54.979548355107326 70.68573946844153 86.39380307349877 102.10176097875603 117.80972452281648 133.51768777691686 149.2256510455469 164.9336143134629 180.64157758141369" unit="1/m" description="Experimental model with loads = 2: each mode's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's); element k is mode k (12 elements)">
      <Dimension start="12"/>
    </Float64>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="10"/>
    <Output valueReference="11"/>
    <Output valueReference="26"/>
    <Output valueReference="27"/>
    <Output valueReference="29"/>
    <Output valueReference="30"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
  </ModelStructure>

</fmiModelDescription>
