<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="DynamicForceSensor"
  guid="{5f3c8a2e-9b1d-4e67-a0c4-d7f1e2b3c4a5}"
  description="Dynamic force sensor: estimates the tip force of a clamped-free beam from one strain gauge by inverting its truncated modal model with the regularised backward-Euler scheme, eq. (12) of Dynamic Force/Torque Sensors: Theory and Experiments. The force output after fmi2DoStep(t_j, h) is the estimate for the strain sample taken at t_j (one-step delay)."
  generationTool="dynfts 0.1.0"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="DynamicForceSensor"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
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
      description="Structural damping xi of PDE (1) [N m2 s], &gt;= 0 (zeta_k = xi omega_k / EI; the default gives 0.5 % on mode 1)">
      <Real start="5.205092280604698e-5" unit="N.m2.s"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="gauge.position" valueReference="5" causality="parameter" variability="fixed" initial="exact"
      description="Gauge position h [m] from the clamp, in (0, beam.length); must be minimum phase for modes with eq. (12) (estimator = 0), not with the Kalman filter">
      <Real start="0.1" unit="m"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="gauge.strainPerCurvature" valueReference="6" causality="parameter" variability="fixed" initial="exact"
      description="Gauge distance from the neutral axis c [m]: strain = c * curvature, &gt; 0">
      <Real start="0.001" unit="m"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="modes" valueReference="7" causality="parameter" variability="fixed" initial="exact"
      description="Number of modes N of the inverse model, 1 to 12">
      <Integer start="3" min="1" max="12"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="alpha" valueReference="8" causality="parameter" variability="tunable" initial="exact"
      description="Regularisation alpha of eq. (12) (estimator = 0), &gt;= 0.5 (0.5 is backward Euler; larger low-passes the estimate)">
      <Real start="0.5" min="0.5" unit="1"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="strain" valueReference="9" causality="input" variability="continuous"
      description="Gauge strain sample [1] at the start of the step; a non-finite sample is skipped with a warning">
      <Real start="0" unit="1"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="force" valueReference="10" causality="output" variability="continuous" initial="calculated"
      description="Dynamic tip-force estimate [N]. After fmi2DoStep(t_j, h) it is the estimate for the strain sample taken at t_j, computed from the samples up to and including t_j (one-step delay)">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="forceQuasiStatic" valueReference="11" causality="output" variability="continuous" initial="calculated"
      description="Quasi-static estimate strain EI / (c (L - h)) [N] of the same sample, for comparison">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="design.sigmaMin" valueReference="12" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Smallest singular value of the invertibility matrix M(h) for this gauge position and N">
      <Real/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="design.minimumPhase" valueReference="13" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Whether every transmission zero of G(s) is in the open left half-plane (always true with eq. (12), which refuses other gauge positions; the Kalman filter runs at any)">
      <Boolean/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="design.firstNaturalFrequency" valueReference="14" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="First natural frequency of the beam [Hz]">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="alphaAuto" valueReference="15" causality="parameter" variability="fixed" initial="exact"
      description="Choose eq. (12)'s alpha automatically from the data (estimator = 0; refused with the Kalman filter): every 512 samples, the alpha of least predicted force error (propagated gauge noise plus smoothing and discretisation bias) over the last 4096 samples, on the grid 0.5 sqrt(2)^k, k = 0..15 (with several gauges or the moment: the least sum of each load's predicted error relative to its power, over the grid points where eq. (12) is stable); alpha is the value used until the first choice (after 1024 samples)">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="gauge.noiseStd" valueReference="16" causality="parameter" variability="fixed" initial="exact"
      description="Gauge noise standard deviation [1] (strain), &gt;= 0: the Kalman filter's measurement noise (0: each gauge's strain under a 2.5 mN tip force, 9.4e-8 on the default steel strip, about a foil gauge through a 16-bit bridge amplifier) and alphaAuto's (0: estimated from the data, the A/D step or the spectral floor)">
      <Real start="0" min="0" unit="1"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="estimator" valueReference="17" causality="parameter" variability="fixed" initial="exact"
      description="Force estimator: 1 (the default) = the augmented Kalman filter on the exactly sampled modal model (random-walk force, static correction of the truncated modes, so a held load reads exactly from the first output; gauge.noiseStd and kalman.forceRateStd tune it), whose estimate is kalman.lag samples late; 0 = eq. (12) of the seed (regularised backward Euler at alpha, which alpha and alphaAuto tune; a held load reads the N modes' static gain)">
      <Integer start="1" min="0" max="1"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="kalman.forceRateStd" valueReference="18" causality="parameter" variability="fixed" initial="exact"
      description="Kalman: standard deviation of the force's rate of change [N/s] (the random walk steps by this times the sampling period); &gt; 0 with estimator = 1, where 0 is refused at fmi2ExitInitializationMode (FMI's min is inclusive, so the declared min is 0, which the other estimators accept); dynfts simulate --estimator kalman --json reports a maximum-likelihood value for a record">
      <Real start="1500" min="0" unit="N/s"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="kalman.lag" valueReference="19" causality="parameter" variability="fixed" initial="exact"
      description="Kalman: delay of the estimate [samples], 1..64; above 1 a fixed-lag smoother">
      <Integer start="1" min="1" max="64"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="estimator.delaySamples" valueReference="20" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Samples by which force lags the seed's timing: 0 for eq. (12), kalman.lag for the Kalman filter (after fmi2DoStep(t_j, h), force estimates the sample at t_j minus this many periods)">
      <Integer/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="damping.model" valueReference="21" causality="parameter" variability="fixed" initial="exact"
      description="How the beam's modes are damped: 0 = PDE (1)'s structural damping beam.damping, 1 = one ratio per mode damping.ratio[k] (k &lt;= modes)">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="model.kind" valueReference="22" causality="parameter" variability="fixed" initial="exact"
      description="The model inverted: 0 = the beam (beam.*, gauge.*), 1 = the experimental modal model modal.* (its first modes entries; with gauges &gt;= 2 also gaugeK.modal.*, with loads = 2 also modal.momentStaticGain and modal.slopePerDeflection; the gauges' positions for the record only)">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="modal.staticResidual" valueReference="23" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of the modes beyond modes [1/N] (the default is the steel beam's 3-mode residual)">
      <Real start="-1.2817263169341377e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="gauges" valueReference="24" causality="parameter" variability="fixed" initial="exact"
      description="Number of strain gauges p, 1 to 4: gauge 1 is strain, gauge.position and gauge.strainPerCurvature; gauge k = 2..4 is gaugeK.strain, gaugeK.position and gaugeK.strainPerCurvature">
      <Integer start="1" min="1" max="4"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="loads" valueReference="25" causality="parameter" variability="fixed" initial="exact"
      description="The tip loads estimated: 1 = the force; 2 = the force and the moment (needs gauges &gt;= 2)">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="moment" valueReference="26" causality="output" variability="continuous"
      description="Estimated tip moment T [N m] (0 with loads = 1); timing as force">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="momentQuasiStatic" valueReference="27" causality="output" variability="continuous"
      description="Quasi-static tip moment [N m] from the least-squares static relation (0 with loads = 1)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="kalman.momentRateStd" valueReference="28" causality="parameter" variability="fixed" initial="exact"
      description="Kalman with loads = 2: moment-rate standard deviation [N m/s], &gt; 0">
      <Real start="10.0" unit="N.m/s" min="0"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="forceStd" valueReference="29" causality="output" variability="continuous"
      description="Standard deviation of force [N] with the Kalman filter: its steady-state posterior under its own model (white gauge noise, a random-walk force), which leaves out model error and the parameters' uncertainty; 0 where none is known: with eq. (12), and until the filter is built at the second step (the first re-takes the sample of initialisation; the sampling period is known from the second)">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="momentStd" valueReference="30" causality="output" variability="continuous"
      description="Standard deviation of moment [N m] with the Kalman filter and loads = 2, as forceStd (0 with loads = 1)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="beam.clampRotationCompliance" valueReference="32" causality="parameter" variability="fixed" initial="exact"
      description="Clamp rotational compliance 1/k_r [rad/(N m)], &gt;= 0; 0 (the default) is a rigid clamp in rotation (identify's grey-box ends: clampRotationCompliance)">
      <Real start="0" unit="rad/(N.m)" min="0"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="beam.clampTranslationCompliance" valueReference="33" causality="parameter" variability="fixed" initial="exact"
      description="Clamp translational compliance 1/k_t [m/N], &gt;= 0; 0 (the default) is a rigid clamp in translation">
      <Real start="0" unit="m/N" min="0"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="beam.tipMass" valueReference="34" causality="parameter" variability="fixed" initial="exact"
      description="Mass of a body at the tip M [kg], &gt;= 0; 0 (the default) is a free tip">
      <Real start="0" unit="kg" min="0"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="beam.tipInertia" valueReference="35" causality="parameter" variability="fixed" initial="exact"
      description="Rotary inertia of the tip body about the beam's end J [kg m2], &gt;= 0 (default 0)">
      <Real start="0" unit="kg.m2" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[1]" valueReference="100" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 1 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[2]" valueReference="101" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 2 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[3]" valueReference="102" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 3 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[4]" valueReference="103" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 4 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[5]" valueReference="104" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 5 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[6]" valueReference="105" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 6 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[7]" valueReference="106" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 7 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[8]" valueReference="107" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 8 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[9]" valueReference="108" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 9 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[10]" valueReference="109" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 10 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[11]" valueReference="110" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 11 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.q[12]" valueReference="111" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal displacement of mode 12 [kg^1/2 m] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[1]" valueReference="200" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 1 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[2]" valueReference="201" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 2 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[3]" valueReference="202" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 3 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[4]" valueReference="203" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 4 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[5]" valueReference="204" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 5 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[6]" valueReference="205" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 6 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[7]" valueReference="206" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 7 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[8]" valueReference="207" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 8 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[9]" valueReference="208" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 9 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[10]" valueReference="209" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 10 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[11]" valueReference="210" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 11 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="estimator.qdot[12]" valueReference="211" causality="local" variability="continuous" initial="calculated"
      description="Estimator modal velocity of mode 12 [kg^1/2 m/s] (mass-normalised modes); 0 for k &gt; modes">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="alphaActive" valueReference="300" causality="local" variability="continuous" initial="calculated"
      description="The alpha of the next step [1]: alpha from the moment it is set, or the automatic choice with alphaAuto (before it runs, the grid point nearest alpha); 0 with the Kalman filter">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 400 -->
    <ScalarVariable name="damping.ratio[1]" valueReference="400" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 1 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 401 -->
    <ScalarVariable name="damping.ratio[2]" valueReference="401" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 2 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 402 -->
    <ScalarVariable name="damping.ratio[3]" valueReference="402" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 3 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 403 -->
    <ScalarVariable name="damping.ratio[4]" valueReference="403" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 4 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 404 -->
    <ScalarVariable name="damping.ratio[5]" valueReference="404" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 5 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 405 -->
    <ScalarVariable name="damping.ratio[6]" valueReference="405" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 6 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 406 -->
    <ScalarVariable name="damping.ratio[7]" valueReference="406" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 7 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 407 -->
    <ScalarVariable name="damping.ratio[8]" valueReference="407" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 8 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 408 -->
    <ScalarVariable name="damping.ratio[9]" valueReference="408" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 9 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 409 -->
    <ScalarVariable name="damping.ratio[10]" valueReference="409" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 10 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 410 -->
    <ScalarVariable name="damping.ratio[11]" valueReference="410" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 11 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 411 -->
    <ScalarVariable name="damping.ratio[12]" valueReference="411" causality="parameter" variability="fixed" initial="exact"
      description="Damping ratio of mode 12 with damping.model = 1 [1], in [0, 1)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 500 -->
    <ScalarVariable name="modal.frequency[1]" valueReference="500" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 1 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="40.7690352733844" unit="Hz"/>
    </ScalarVariable>
    <!-- 501 -->
    <ScalarVariable name="modal.frequency[2]" valueReference="501" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 2 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="255.495182822171" unit="Hz"/>
    </ScalarVariable>
    <!-- 502 -->
    <ScalarVariable name="modal.frequency[3]" valueReference="502" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 3 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="715.3939100408193" unit="Hz"/>
    </ScalarVariable>
    <!-- 503 -->
    <ScalarVariable name="modal.frequency[4]" valueReference="503" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 4 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="1401.8865402307624" unit="Hz"/>
    </ScalarVariable>
    <!-- 504 -->
    <ScalarVariable name="modal.frequency[5]" valueReference="504" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 5 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="2317.41889918748" unit="Hz"/>
    </ScalarVariable>
    <!-- 505 -->
    <ScalarVariable name="modal.frequency[6]" valueReference="505" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 6 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="3461.8225586601643" unit="Hz"/>
    </ScalarVariable>
    <!-- 506 -->
    <ScalarVariable name="modal.frequency[7]" valueReference="506" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 7 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="4835.107576955993" unit="Hz"/>
    </ScalarVariable>
    <!-- 507 -->
    <ScalarVariable name="modal.frequency[8]" valueReference="507" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 8 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="6437.273399501763" unit="Hz"/>
    </ScalarVariable>
    <!-- 508 -->
    <ScalarVariable name="modal.frequency[9]" valueReference="508" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 9 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="8268.32005544529" unit="Hz"/>
    </ScalarVariable>
    <!-- 509 -->
    <ScalarVariable name="modal.frequency[10]" valueReference="509" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 10 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="10328.24754330303" unit="Hz"/>
    </ScalarVariable>
    <!-- 510 -->
    <ScalarVariable name="modal.frequency[11]" valueReference="510" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 11 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="12617.055863148771" unit="Hz"/>
    </ScalarVariable>
    <!-- 511 -->
    <ScalarVariable name="modal.frequency[12]" valueReference="511" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: natural frequency of mode 12 [Hz], &gt; 0 and increasing with k (default: the steel beam's)">
      <Real start="15134.7450149789" unit="Hz"/>
    </ScalarVariable>
    <!-- 600 -->
    <ScalarVariable name="modal.dampingRatio[1]" valueReference="600" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 1 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.005" unit="1"/>
    </ScalarVariable>
    <!-- 601 -->
    <ScalarVariable name="modal.dampingRatio[2]" valueReference="601" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 2 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.03133446512885333" unit="1"/>
    </ScalarVariable>
    <!-- 602 -->
    <ScalarVariable name="modal.dampingRatio[3]" valueReference="602" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 3 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.08773740968404224" unit="1"/>
    </ScalarVariable>
    <!-- 603 -->
    <ScalarVariable name="modal.dampingRatio[4]" valueReference="603" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 4 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.17193030578601504" unit="1"/>
    </ScalarVariable>
    <!-- 604 -->
    <ScalarVariable name="modal.dampingRatio[5]" valueReference="604" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 5 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.2842131146405101" unit="1"/>
    </ScalarVariable>
    <!-- 605 -->
    <ScalarVariable name="modal.dampingRatio[6]" valueReference="605" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 6 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.42456517985356595" unit="1"/>
    </ScalarVariable>
    <!-- 606 -->
    <ScalarVariable name="modal.dampingRatio[7]" valueReference="606" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 7 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.5929877349970724" unit="1"/>
    </ScalarVariable>
    <!-- 607 -->
    <ScalarVariable name="modal.dampingRatio[8]" valueReference="607" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 8 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.7894807120570085" unit="1"/>
    </ScalarVariable>
    <!-- 608 -->
    <ScalarVariable name="modal.dampingRatio[9]" valueReference="608" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 9 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.99" unit="1"/>
    </ScalarVariable>
    <!-- 609 -->
    <ScalarVariable name="modal.dampingRatio[10]" valueReference="609" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 10 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.99" unit="1"/>
    </ScalarVariable>
    <!-- 610 -->
    <ScalarVariable name="modal.dampingRatio[11]" valueReference="610" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 11 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.99" unit="1"/>
    </ScalarVariable>
    <!-- 611 -->
    <ScalarVariable name="modal.dampingRatio[12]" valueReference="611" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: damping ratio of mode 12 [1], in [0, 1) (default: the steel beam's)">
      <Real start="0.99" unit="1"/>
    </ScalarVariable>
    <!-- 700 -->
    <ScalarVariable name="modal.staticGain[1]" valueReference="700" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 1 at the gauge [1/N] (default: the steel beam's)">
      <Real start="2.8969423077348284e-5" unit="1/N"/>
    </ScalarVariable>
    <!-- 701 -->
    <ScalarVariable name="modal.staticGain[2]" valueReference="701" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 2 at the gauge [1/N] (default: the steel beam's)">
      <Real start="9.716573172957664e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 702 -->
    <ScalarVariable name="modal.staticGain[3]" valueReference="702" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 3 at the gauge [1/N] (default: the steel beam's)">
      <Real start="9.573006662819083e-8" unit="1/N"/>
    </ScalarVariable>
    <!-- 703 -->
    <ScalarVariable name="modal.staticGain[4]" valueReference="703" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 4 at the gauge [1/N] (default: the steel beam's)">
      <Real start="-1.7546090266577175e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 704 -->
    <ScalarVariable name="modal.staticGain[5]" valueReference="704" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 5 at the gauge [1/N] (default: the steel beam's)">
      <Real start="1.2780533024589647e-9" unit="1/N"/>
    </ScalarVariable>
    <!-- 705 -->
    <ScalarVariable name="modal.staticGain[6]" valueReference="705" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 6 at the gauge [1/N] (default: the steel beam's)">
      <Real start="7.105279219380002e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 706 -->
    <ScalarVariable name="modal.staticGain[7]" valueReference="706" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 7 at the gauge [1/N] (default: the steel beam's)">
      <Real start="2.647107903824328e-11" unit="1/N"/>
    </ScalarVariable>
    <!-- 707 -->
    <ScalarVariable name="modal.staticGain[8]" valueReference="707" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 8 at the gauge [1/N] (default: the steel beam's)">
      <Real start="-3.821061121933208e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 708 -->
    <ScalarVariable name="modal.staticGain[9]" valueReference="708" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 9 at the gauge [1/N] (default: the steel beam's)">
      <Real start="6.689353615603232e-13" unit="1/N"/>
    </ScalarVariable>
    <!-- 709 -->
    <ScalarVariable name="modal.staticGain[10]" valueReference="709" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 10 at the gauge [1/N] (default: the steel beam's)">
      <Real start="2.381547790515901e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 710 -->
    <ScalarVariable name="modal.staticGain[11]" valueReference="710" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 11 at the gauge [1/N] (default: the steel beam's)">
      <Real start="1.8943797801399692e-14" unit="1/N"/>
    </ScalarVariable>
    <!-- 711 -->
    <ScalarVariable name="modal.staticGain[12]" valueReference="711" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model: static strain per newton at the tip of mode 12 at the gauge [1/N] (default: the steel beam's)">
      <Real start="-1.625215032847131e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 900 -->
    <ScalarVariable name="gauge2.position" valueReference="900" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 2: position h2 [m] from the clamp, in (0, beam.length) (used with gauges &gt;= 2)">
      <Real start="0.15" unit="m"/>
    </ScalarVariable>
    <!-- 901 -->
    <ScalarVariable name="gauge2.strainPerCurvature" valueReference="901" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 2: strain per curvature c2 [m], non-zero (negative on the other surface)">
      <Real start="0.001" unit="m"/>
    </ScalarVariable>
    <!-- 902 -->
    <ScalarVariable name="gauge2.strain" valueReference="902" causality="input" variability="continuous"
      description="Gauge 2: measured strain [1] (used with gauges &gt;= 2)">
      <Real start="0" unit="1"/>
    </ScalarVariable>
    <!-- 910 -->
    <ScalarVariable name="gauge3.position" valueReference="910" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 3: position h3 [m] from the clamp, in (0, beam.length) (used with gauges &gt;= 3)">
      <Real start="0.05" unit="m"/>
    </ScalarVariable>
    <!-- 911 -->
    <ScalarVariable name="gauge3.strainPerCurvature" valueReference="911" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 3: strain per curvature c3 [m], non-zero (negative on the other surface)">
      <Real start="0.001" unit="m"/>
    </ScalarVariable>
    <!-- 912 -->
    <ScalarVariable name="gauge3.strain" valueReference="912" causality="input" variability="continuous"
      description="Gauge 3: measured strain [1] (used with gauges &gt;= 3)">
      <Real start="0" unit="1"/>
    </ScalarVariable>
    <!-- 920 -->
    <ScalarVariable name="gauge4.position" valueReference="920" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 4: position h4 [m] from the clamp, in (0, beam.length) (used with gauges &gt;= 4)">
      <Real start="0.18" unit="m"/>
    </ScalarVariable>
    <!-- 921 -->
    <ScalarVariable name="gauge4.strainPerCurvature" valueReference="921" causality="parameter" variability="fixed" initial="exact"
      description="Gauge 4: strain per curvature c4 [m], non-zero (negative on the other surface)">
      <Real start="0.001" unit="m"/>
    </ScalarVariable>
    <!-- 922 -->
    <ScalarVariable name="gauge4.strain" valueReference="922" causality="input" variability="continuous"
      description="Gauge 4: measured strain [1] (used with gauges &gt;= 4)">
      <Real start="0" unit="1"/>
    </ScalarVariable>
    <!-- 930 -->
    <ScalarVariable name="gauge2.modal.staticGain[1]" valueReference="930" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 1 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="8.300800843383001e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 931 -->
    <ScalarVariable name="gauge2.modal.staticGain[2]" valueReference="931" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 2 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="5.680990091503934e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 932 -->
    <ScalarVariable name="gauge2.modal.staticGain[3]" valueReference="932" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 3 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="3.522848820583209e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 933 -->
    <ScalarVariable name="gauge2.modal.staticGain[4]" valueReference="933" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 4 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="1.7001200154977927e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 934 -->
    <ScalarVariable name="gauge2.modal.staticGain[5]" valueReference="934" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 5 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="4.281009843694518e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 935 -->
    <ScalarVariable name="gauge2.modal.staticGain[6]" valueReference="935" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 6 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="-2.652242690841893e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 936 -->
    <ScalarVariable name="gauge2.modal.staticGain[7]" valueReference="936" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 7 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="-4.678149895622459e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 937 -->
    <ScalarVariable name="gauge2.modal.staticGain[8]" valueReference="937" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 8 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="-3.522727764880377e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 938 -->
    <ScalarVariable name="gauge2.modal.staticGain[9]" valueReference="938" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 9 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="-1.13578271831862e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 939 -->
    <ScalarVariable name="gauge2.modal.staticGain[10]" valueReference="939" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 10 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="9.12347049913331e-8" unit="1/N"/>
    </ScalarVariable>
    <!-- 940 -->
    <ScalarVariable name="gauge2.modal.staticGain[11]" valueReference="940" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 11 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="1.8014838795027415e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 941 -->
    <ScalarVariable name="gauge2.modal.staticGain[12]" valueReference="941" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of mode 12 [1/N] (default: the steel beam's at gauge2.position's default)">
      <Real start="1.5016402500793808e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 942 -->
    <ScalarVariable name="gauge2.modal.staticResidual" valueReference="942" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 2: static strain per newton at the tip of the modes beyond modes [1/N] (default: the steel beam's 3-mode residual at gauge2.position's default)">
      <Real start="1.2453602445298608e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 943 -->
    <ScalarVariable name="gauge2.modal.momentStaticGain" valueReference="943" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2, gauge 2: static strain per newton metre of tip moment [1/(N.m)], non-zero (a static moment calibration; default: the steel beam's)">
      <Real start="0.000375" unit="1/(N.m)"/>
    </ScalarVariable>
    <!-- 950 -->
    <ScalarVariable name="gauge3.modal.staticGain[1]" valueReference="950" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 1 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="5.612153993131839e-5" unit="1/N"/>
    </ScalarVariable>
    <!-- 951 -->
    <ScalarVariable name="gauge3.modal.staticGain[2]" valueReference="951" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 2 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="1.8378043253228849e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 952 -->
    <ScalarVariable name="gauge3.modal.staticGain[3]" valueReference="952" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 3 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="-2.8272830486735525e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 953 -->
    <ScalarVariable name="gauge3.modal.staticGain[4]" valueReference="953" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 4 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="1.5419634543244407e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 954 -->
    <ScalarVariable name="gauge3.modal.staticGain[5]" valueReference="954" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 5 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="-3.8426385170190277e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 955 -->
    <ScalarVariable name="gauge3.modal.staticGain[6]" valueReference="955" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 6 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="-2.785902793976471e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 956 -->
    <ScalarVariable name="gauge3.modal.staticGain[7]" valueReference="956" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 7 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="4.721791348382801e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 957 -->
    <ScalarVariable name="gauge3.modal.staticGain[8]" valueReference="957" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 8 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="-3.537672561091483e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 958 -->
    <ScalarVariable name="gauge3.modal.staticGain[9]" valueReference="958" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 9 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="1.1410877086476428e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 959 -->
    <ScalarVariable name="gauge3.modal.staticGain[10]" valueReference="959" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 10 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="9.104107157191542e-8" unit="1/N"/>
    </ScalarVariable>
    <!-- 960 -->
    <ScalarVariable name="gauge3.modal.staticGain[11]" valueReference="960" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 11 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="-1.8007611845657133e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 961 -->
    <ScalarVariable name="gauge3.modal.staticGain[12]" valueReference="961" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of mode 12 [1/N] (default: the steel beam's at gauge3.position's default)">
      <Real start="1.501365559474863e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 962 -->
    <ScalarVariable name="gauge3.modal.staticResidual" valueReference="962" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 3: static strain per newton at the tip of the modes beyond modes [1/N] (default: the steel beam's 3-mode residual at gauge3.position's default)">
      <Real start="1.117938792032288e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 963 -->
    <ScalarVariable name="gauge3.modal.momentStaticGain" valueReference="963" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2, gauge 3: static strain per newton metre of tip moment [1/(N.m)], non-zero (a static moment calibration; default: the steel beam's)">
      <Real start="0.000375" unit="1/(N.m)"/>
    </ScalarVariable>
    <!-- 970 -->
    <ScalarVariable name="gauge4.modal.staticGain[1]" valueReference="970" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 1 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="1.4311797754615283e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 971 -->
    <ScalarVariable name="gauge4.modal.staticGain[2]" valueReference="971" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 2 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="1.2611495644452699e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 972 -->
    <ScalarVariable name="gauge4.modal.staticGain[3]" valueReference="972" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 3 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="1.1089750346832635e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 973 -->
    <ScalarVariable name="gauge4.modal.staticGain[4]" valueReference="973" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 4 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="9.553399094434205e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 974 -->
    <ScalarVariable name="gauge4.modal.staticGain[5]" valueReference="974" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 5 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="8.064361046560555e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 975 -->
    <ScalarVariable name="gauge4.modal.staticGain[6]" valueReference="975" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 6 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="6.64089553696841e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 976 -->
    <ScalarVariable name="gauge4.modal.staticGain[7]" valueReference="976" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 7 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="5.30501424792317e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 977 -->
    <ScalarVariable name="gauge4.modal.staticGain[8]" valueReference="977" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 8 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="4.0771476420698294e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 978 -->
    <ScalarVariable name="gauge4.modal.staticGain[9]" valueReference="978" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 9 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="2.97489812050432e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 979 -->
    <ScalarVariable name="gauge4.modal.staticGain[10]" valueReference="979" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 10 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="2.0118630500481372e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 980 -->
    <ScalarVariable name="gauge4.modal.staticGain[11]" valueReference="980" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 11 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="1.196811398352999e-7" unit="1/N"/>
    </ScalarVariable>
    <!-- 981 -->
    <ScalarVariable name="gauge4.modal.staticGain[12]" valueReference="981" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of mode 12 [1/N] (default: the steel beam's at gauge4.position's default)">
      <Real start="5.3321915975671254e-8" unit="1/N"/>
    </ScalarVariable>
    <!-- 982 -->
    <ScalarVariable name="gauge4.modal.staticResidual" valueReference="982" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model, gauge 4: static strain per newton at the tip of the modes beyond modes [1/N] (default: the steel beam's 3-mode residual at gauge4.position's default)">
      <Real start="3.6986956254099453e-6" unit="1/N"/>
    </ScalarVariable>
    <!-- 983 -->
    <ScalarVariable name="gauge4.modal.momentStaticGain" valueReference="983" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2, gauge 4: static strain per newton metre of tip moment [1/(N.m)], non-zero (a static moment calibration; default: the steel beam's)">
      <Real start="0.000375" unit="1/(N.m)"/>
    </ScalarVariable>
    <!-- 990 -->
    <ScalarVariable name="modal.momentStaticGain" valueReference="990" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: gauge 1's static strain per newton metre of tip moment [1/(N.m)], non-zero (a static moment calibration; default: the steel beam's)">
      <Real start="0.000375" unit="1/(N.m)"/>
    </ScalarVariable>
    <!-- 1000 -->
    <ScalarVariable name="modal.slopePerDeflection[1]" valueReference="1000" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 1's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="6.882527423362676" unit="1/m"/>
    </ScalarVariable>
    <!-- 1001 -->
    <ScalarVariable name="modal.slopePerDeflection[2]" valueReference="1001" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 2's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="23.903892051058158" unit="1/m"/>
    </ScalarVariable>
    <!-- 1002 -->
    <ScalarVariable name="modal.slopePerDeflection[3]" valueReference="1002" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 3's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="39.24333023244751" unit="1/m"/>
    </ScalarVariable>
    <!-- 1003 -->
    <ScalarVariable name="modal.slopePerDeflection[4]" valueReference="1003" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 4's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="54.979548355107326" unit="1/m"/>
    </ScalarVariable>
    <!-- 1004 -->
    <ScalarVariable name="modal.slopePerDeflection[5]" valueReference="1004" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 5's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="70.68573946844153" unit="1/m"/>
    </ScalarVariable>
    <!-- 1005 -->
    <ScalarVariable name="modal.slopePerDeflection[6]" valueReference="1005" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 6's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="86.39380307349877" unit="1/m"/>
    </ScalarVariable>
    <!-- 1006 -->
    <ScalarVariable name="modal.slopePerDeflection[7]" valueReference="1006" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 7's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="102.10176097875603" unit="1/m"/>
    </ScalarVariable>
    <!-- 1007 -->
    <ScalarVariable name="modal.slopePerDeflection[8]" valueReference="1007" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 8's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="117.80972452281648" unit="1/m"/>
    </ScalarVariable>
    <!-- 1008 -->
    <ScalarVariable name="modal.slopePerDeflection[9]" valueReference="1008" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 9's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="133.51768777691686" unit="1/m"/>
    </ScalarVariable>
    <!-- 1009 -->
    <ScalarVariable name="modal.slopePerDeflection[10]" valueReference="1009" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 10's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="149.2256510455469" unit="1/m"/>
    </ScalarVariable>
    <!-- 1010 -->
    <ScalarVariable name="modal.slopePerDeflection[11]" valueReference="1010" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 11's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="164.9336143134629" unit="1/m"/>
    </ScalarVariable>
    <!-- 1011 -->
    <ScalarVariable name="modal.slopePerDeflection[12]" valueReference="1011" causality="parameter" variability="fixed" initial="exact"
      description="Experimental model with loads = 2: mode 12's tip slope per tip deflection phi'(L)/phi(L) [1/m], how the moment drives it relative to the force (from the beam fitted to the hammer record; default: the steel beam's)">
      <Real start="180.64157758141369" unit="1/m"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="20"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
