$schema: "https://json-schema.org/draft/2020-12/schema"
title: dpnc study configuration
description: >
  The study of Song et al. 2023 (soil target, DEM scenes, vehicle, lambda sweep, fidelity).
  Units are in the key names; SI is used inside the code.
type: object
additionalProperties: false
required: [fidelity, fidelity_presets, soil, direct_shear, calibration, dem_soil, vehicle, grouser, influence_range,
           traction, track_check, dem_run, fidelity_study, convergence, scale_transfer,
           operating_strength, calibrate]

$defs:
  name:
    description: >-
      A name that becomes part of file names and wildcards: letters, digits, "_" and "-" (no "/",
      ".", quotes, braces, spaces or control characters), 1 to 64 of them.
    type: string
    pattern: "^[A-Za-z0-9_-]{1,64}(?![\\s\\S])"   # (?!...): nothing after, not even a newline
  fidelity_preset:
    type: object
    additionalProperties: false
    required: [radius_scale, shear_speed_m_s, shear_distance_mm, record_interval_mm]
    properties:
      radius_scale:
        description: Particle radii are multiplied by this (1 = the paper's 0.1-0.4 mm); larger means fewer discs.
        type: number
        minimum: 0.5
        maximum: 4.0
      shear_speed_m_s:
        description: Speed of the moving half of the shear box, m/s (sets the inertial number).
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
      shear_distance_mm:
        description: Shear displacement at the end of a direct-shear run, mm.
        type: number
        minimum: 1.0
        maximum: 30.0
      record_interval_mm:
        description: Shear displacement between two rows of a recorded curve, mm.
        type: number
        minimum: 0.001
        maximum: 1.0
      shear_local_damping:
        description: Local damping while shearing at this preset (0 = none, below 1); absent or null is dem_soil's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/properties/dem_soil/properties/shear_local_damping"}
      shear_ramp_mm:
        description: The moving boundary reaches the shear speed over this much shear at this preset, mm (shorter than shear_distance_mm); absent or null is dem_soil's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/properties/dem_soil/properties/shear_ramp_mm"}
      residual_shear_speed_m_s:
        description: The speed of the curve's residual tail at this preset, m/s (with residual_shear_from_mm; dem_soil.residual_shear_speed_m_s says how); absent or null is dem_soil's.
        $ref: "#/properties/dem_soil/properties/residual_shear_speed_m_s"   # a number, or null
      residual_shear_from_mm:
        description: The shear at which this preset's change to its residual speed starts, mm; absent or null is dem_soil's.
        $ref: "#/properties/dem_soil/properties/residual_shear_from_mm"   # a number, or null
      timestep_safety:
        description: The time step as a fraction of the critical one at this preset (a cost lever, docs/convergence.md "Cost levers"); absent or null is dem_soil's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/properties/dem_soil/properties/timestep_safety"}
      monitor_interval_steps:
        description: The servo, the ramp and the recorder's means run every this many steps at this preset (a cost lever); absent or null is dem_soil's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/properties/dem_soil/properties/monitor_interval_steps"}
      servo_stiffness_interval_steps:
        description: The servo re-reads its plate's contact stiffness every this many steps at this preset (a cost lever); absent or null is dem_soil's.
        $ref: "#/properties/dem_soil/properties/servo_stiffness_interval_steps"   # a number, or null
      off_track_drag_time_ms:
        description: The track check's drag on the discs off the track at this preset (track_check.off_track_drag_time_ms says what), ms; absent or null is track_check's.
        $ref: "#/properties/track_check/properties/off_track_drag_time_ms"   # a number, or null

properties:
  fidelity:
    description: Name of the fidelity preset used by every DEM scene (a key of fidelity_presets).
    $ref: "#/$defs/name"
  fidelity_presets:
    description: Named speed-accuracy presets (draft, standard, paper, or your own; names of letters, digits, "_" and "-").
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties: {$ref: "#/$defs/fidelity_preset"}
  soil:
    type: object
    additionalProperties: false
    required: [name, cohesion_kpa, friction_angle_deg]
    properties:
      name: {type: string, description: Free text naming the soil.}
      cohesion_kpa:
        description: Target Mohr-Coulomb cohesion c of the soil, kPa.
        type: number
        minimum: 0.0
        maximum: 100.0
      friction_angle_deg:
        description: Target Mohr-Coulomb friction angle phi of the soil, degrees.
        type: number
        minimum: 0.0
        maximum: 45.0
  direct_shear:
    type: object
    additionalProperties: false
    required: [normal_stresses_kpa, box_length_mm, box_height_mm, radius_min_mm, radius_max_mm,
               particle_density_kg_m3, packing_seeds]
    properties:
      normal_stresses_kpa:
        description: Constant normal stresses of the direct-shear runs, kPa (at least two, for a Mohr-Coulomb line).
        type: array
        minItems: 2
        uniqueItems: true
        items: {type: number, minimum: 0.1, maximum: 1000.0}
      box_length_mm:
        description: Length of the shear box along the shear direction, mm.
        type: number
        minimum: 10.0
        maximum: 500.0
      box_height_mm:
        description: Height of the sample (the shear plane is at half height), mm.
        type: number
        minimum: 5.0
        maximum: 200.0
      radius_min_mm:
        description: Smallest particle radius before the fidelity's radius_scale, mm.
        type: number
        exclusiveMinimum: 0.0
        maximum: 5.0
      radius_max_mm:
        description: Largest particle radius before the fidelity's radius_scale, mm (at least radius_min_mm).
        type: number
        exclusiveMinimum: 0.0
        maximum: 5.0
      particle_density_kg_m3:
        description: Density of the particles' solid, kg/m3.
        type: number
        minimum: 500.0
        maximum: 10000.0
      packing_seeds:
        description: Seeds of the random particle clouds; each normal stress runs once per seed (replicates), the other scenes use the first.
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
  calibration:
    description: How the calibration check reads the direct-shear curves and what it accepts.
    type: object
    additionalProperties: false
    required: [peak_window_mm, cohesion_tolerance, friction_angle_tolerance_deg]
    properties:
      peak_window_mm:
        description: Width of the moving average whose maximum is a curve's peak, mm (0 = the raw maximum).
        type: number
        minimum: 0.0
        maximum: 10.0
      cohesion_tolerance:
        description: Accepted relative error of the fitted cohesion against soil.cohesion_kpa.
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
      friction_angle_tolerance_deg:
        description: Accepted error of the fitted friction angle against soil.friction_angle_deg, degrees.
        type: number
        exclusiveMinimum: 0.0
        maximum: 45.0
  dem_soil:
    description: DEM micro-parameters of the bonded soil (YADE CohFrictMat).
    type: object
    additionalProperties: false
    required: [young_modulus_mpa, stiffness_ratio, contact_friction, consolidation_contact_friction,
               bond_strength_kpa, rolling_stiffness, rolling_friction, local_damping, shear_local_damping,
               shear_ramp_mm, residual_shear_speed_m_s, residual_shear_from_mm, timestep_safety,
               monitor_interval_steps, servo_stiffness_interval_steps]
    properties:
      young_modulus_mpa:
        description: Contact modulus E, MPa (kn = 2 E R1 R2 / (R1 + R2)).
        type: number
        minimum: 0.1
        maximum: 1000.0
      stiffness_ratio:
        description: Shear to normal contact stiffness ratio ks/kn.
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
      contact_friction:
        description: Contact friction coefficient (tangent of the contact friction angle).
        type: number
        minimum: 0.0
        maximum: 1.0
      consolidation_contact_friction:
        description: >-
          Contact friction while a packing consolidates, before its bonds (null: contact_friction).
          Set, the packings do not depend on contact_friction, so the trials of a calibration that
          searches it share theirs (the calibrated set keeps the value it was calibrated with).
        type: [number, "null"]
        minimum: 0.0
        maximum: 1.0
      bond_strength_kpa:
        description: Normal and shear strength of a contact bond, kPa on the bond's cross-section 2 min(R1, R2) t.
        type: number
        minimum: 0.0
        maximum: 1000.0
      rolling_stiffness:
        description: Rolling stiffness factor alphaKr (0 disables rolling resistance).
        type: number
        minimum: 0.0
        maximum: 10.0
      rolling_friction:
        description: Rolling friction coefficient etaRoll (used when rolling_stiffness > 0).
        type: number
        minimum: 0.0
        maximum: 10.0
      local_damping:
        description: Cundall local damping coefficient of the Newton integrator while a packing consolidates (and a bed settles under its grousers).
        type: number
        minimum: 0.0
        exclusiveMaximum: 1.0
      shear_local_damping:
        description: Cundall local damping coefficient while shearing (the shear box, the grouser plate, the track's slide); it drags on the discs a moving boundary carries, so 0 reads the soil alone.
        type: number
        minimum: 0.0
        exclusiveMaximum: 1.0
      shear_ramp_mm:
        description: Shear displacement, mm, over which the shear box's moving half and the grouser plate accelerate from rest to the shear speed at a constant rate (0 starts them at full speed, which sends a stress wave of about rho v sqrt(E / rho) into the soil); less than every preset's shear_distance_mm.
        type: number
        minimum: 0.0
        maximum: 10.0
      residual_shear_speed_m_s:
        description: >-
          Speed, m/s, of the shear box's moving half and the grouser plate over the curve's residual
          tail: from residual_shear_from_mm of shear on they change to it at a constant rate over
          shear_ramp_mm (which must be above 0), so the peak is sheared at the shear speed and the tail
          faster (a cost lever, docs/convergence.md: it lowers tau_res by 7-15 %, so no preset sets it). Null:
          the shear speed throughout. Set with residual_shear_from_mm; the track check does not use it.
        type: [number, "null"]
        exclusiveMinimum: 0.0
        maximum: 1.0
      residual_shear_from_mm:
        description: >-
          Shear displacement, mm, at which the change to residual_shear_speed_m_s starts (null with
          it); past every peak the study reads, and the change (this plus shear_ramp_mm) over before
          the residual window, the last fifth of every preset's shear_distance_mm.
        type: [number, "null"]
        exclusiveMinimum: 0.0
        maximum: 100.0
      timestep_safety:
        description: Time step as a fraction of the critical time step (GlobalStiffnessTimeStepper).
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
      monitor_interval_steps:
        description: The normal-stress servo, the speed ramp and the recorder's means run every this many steps in the direct-shear and grouser scenes (1 = every step; the servo's gain is scaled so that it closes the same fraction of the error per step).
        type: integer
        minimum: 1
        maximum: 20
      servo_stiffness_interval_steps:
        description: The normal-stress servo re-reads the summed normal stiffness of its plate's contacts (which sets its gain) every this many steps, and at every call while the plate touches nothing; null re-reads it at every call. A cost lever of the direct-shear and grouser scenes (docs/convergence.md, "Cost levers").
        type: [integer, "null"]
        minimum: 1
        maximum: 200
  vehicle:
    type: object
    additionalProperties: false
    required: [name, mass_t, displaced_mass_t, track_length_m, track_width_m, track_count,
               grouser_height_m, grouser_spacing_m]
    properties:
      name: {type: string, description: Free text naming the vehicle.}
      mass_t:
        description: Vehicle mass in air, t.
        type: number
        exclusiveMinimum: 0.0
        maximum: 1000.0
      displaced_mass_t:
        description: Mass of the water the vehicle displaces, t (above 0, less than mass_t).
        type: number
        exclusiveMinimum: 0.0
        maximum: 1000.0
      track_length_m:
        description: Ground contact length L of one track, m.
        type: number
        exclusiveMinimum: 0.0
        maximum: 50.0
      track_width_m:
        description: Width of one track, m.
        type: number
        exclusiveMinimum: 0.0
        maximum: 10.0
      track_count:
        description: Number of tracks.
        type: integer
        minimum: 1
        maximum: 8
      grouser_height_m:
        description: Grouser height h, m.
        type: number
        exclusiveMinimum: 0.0
        maximum: 2.0
      grouser_spacing_m:
        description: Grouser spacing (pitch) b, m.
        type: number
        exclusiveMinimum: 0.0
        maximum: 5.0
  grouser:
    type: object
    additionalProperties: false
    required: [lambdas, packing_seeds, model_height_mm, bed_length_mm, bed_depth_mm,
               grouser_thickness_mm, normal_stress_kpa]
    properties:
      lambdas:
        description: Grouser height-to-spacing ratios lambda = h/b of the track-shear sweep (dimensionless).
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 0.1, maximum: 5.0}
      packing_seeds:
        description: >
          Seeds of the grouser sweep's soil beds (one consolidated bed per seed; every lambda runs
          on every bed). At least 3 give the per-lambda scatter and the intervals of the traction
          and the recommendation; adding a seed runs only that seed's cases.
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
      model_height_mm:
        description: Target grouser height h in the DEM model, mm; each lambda's h is adjusted so that whole pitches fill the bed.
        type: number
        minimum: 1.0
        maximum: 100.0
      bed_length_mm:
        description: Period of the soil bed along the shear direction, mm (at least one pitch of every lambda).
        type: number
        minimum: 5.0
        maximum: 1000.0
      bed_depth_mm:
        description: Depth of the consolidated soil bed, mm (more than the grouser height).
        type: number
        minimum: 2.0
        maximum: 500.0
      grouser_thickness_mm:
        description: Thickness of a grouser plate in the DEM model, mm.
        type: number
        exclusiveMinimum: 0.0
        maximum: 50.0
      normal_stress_kpa:
        description: Normal stress on the grouser plate, kPa; null takes the vehicle's mean ground pressure.
        type: [number, "null"]
        minimum: 0.1
        maximum: 1000.0
  influence_range:
    description: >
      The shear influence range (paper section 4.3, docs/model.md section 5.3): the direct-shear scene
      in a long box writes the particles' displacement fields; the influence length l(j) measured
      from them modifies the dynamic traction.
    type: object
    additionalProperties: false
    required: [box_length_mm, box_height_mm, normal_stress_kpa, snapshot_displacements_mm, threshold,
               bin_width_mm]
    properties:
      box_length_mm:
        description: Length of the shear box along the shear direction, mm (the paper's 160 mm keeps the far wall out of the influence zone).
        type: number
        minimum: 10.0
        maximum: 1000.0
      box_height_mm:
        description: Height of the sample, mm; the shear plane is at half height (the paper's 40 mm).
        type: number
        minimum: 5.0
        maximum: 500.0
      normal_stress_kpa:
        description: Normal stress held on the top plate, kPa; null takes the grouser scenes' normal stress (the vehicle's mean ground pressure unless grouser.normal_stress_kpa is set).
        type: [number, "null"]
        minimum: 0.1
        maximum: 1000.0
      snapshot_displacements_mm:
        description: Shear displacements j at which the displacement field is written, mm (the paper's 1, 5, 10, 15); those beyond the fidelity's shear_distance_mm are dropped, at least one must remain.
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0.0, maximum: 30.0}
      threshold:
        description: A disc belongs to the influence zone when its displacement is at least this fraction of the wall's displacement j (dimensionless; "of the same order as the box's").
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
      bin_width_mm:
        description: Width of the strips along the shear direction in which the zone is measured, mm (a few disc diameters).
        type: number
        exclusiveMinimum: 0.0
        maximum: 100.0
  traction:
    type: object
    additionalProperties: false
    required: [slips, phases_per_period, fluctuation_limit]
    properties:
      slips:
        description: Slip ratios i = v_j / v_T of the traction study (dimensionless, 0 to 1).
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 0.0, maximum: 1.0}
      phases_per_period:
        description: Phases sampled over one grouser period T = b / v_T.
        type: integer
        minimum: 8
        maximum: 100000
      fluctuation_limit:
        description: Largest accepted (max - min) / mean of the dynamic traction over a period, for the recommended lambda.
        type: number
        exclusiveMinimum: 0.0
        maximum: 10.0
      law:
        description: >-
          The fitted track-shear law (a name of dpnc.laws.LAWS) whose parameters give the static
          and dynamic traction, the influence-range traction and the track check's eq. 4.
        type: string
        enum: [janosi_hanamoto, wong_peak, wong_hump, magic_formula]
        default: magic_formula
      displacement_scale_exponent:
        description: >-
          a in tau_full(j) = tau_model(j (h_model / h_vehicle)^a), the fitted laws carried to the
          vehicle's grouser: 1 is geometric similarity; the scale transfer measures a
          (validation/convergence/scale_transfer_exponents.csv).
        type: number
        minimum: 0.0
        maximum: 2.0
        default: 1.0
  track_check:
    description: >
      The DEM check of the dynamic traction model (paper eq. 4; issue 11): a track segment whose
      grousers enter the soil one pitch apart, for each lambda and slip, against eq. 4 from the
      same lambda's fitted track-shear law at the model's contact.
    type: object
    additionalProperties: false
    required: [lambdas, slips, contact_length_mm, steady_periods, margin_pitches, records_per_period, periods_per_job, off_track_drag_time_ms]
    properties:
      lambdas:
        description: Grouser ratios lambda = h / b checked; each must be one of grouser.lambdas (its fitted law is the model's).
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0.0, maximum: 10.0}
      slips:
        description: Slips i checked (dimensionless); the shoes slide at the fidelity's shear speed, so the track speed is that over i.
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 0.01, maximum: 1.0}
      contact_length_mm:
        description: Track contact length at model scale, mm; each lambda runs the whole number of shoes n (at least 2, at most 40) whose n b is nearest it, and the model's contact is L = n b.
        type: number
        minimum: 5.0
        maximum: 500.0
      steady_periods:
        description: Grouser periods recorded after the start-up (the first n periods, while the initial shoes leave), 2 to 20; one integer for every lambda, or a list of one per lambda of track_check.lambdas, in their order (a cycle that is small against the discs' noise needs more periods to be seen).
        type: [integer, array]
        minimum: 2
        maximum: 20
        minItems: 1
        items: {type: integer, minimum: 2, maximum: 20}
      margin_pitches:
        description: Free bed behind the track's start and ahead of its end, in pitches.
        type: integer
        minimum: 1
        maximum: 5
      records_per_period:
        description: Rows of the traction series per grouser period.
        type: integer
        minimum: 8
        maximum: 256
      off_track_drag_time_ms:
        description: Relaxation time (ms, at the mean disc radius) of a viscous drag on the discs off the track, ahead of its front grouser and behind its rear shoe's plate, while it slides (null, the default, none); that ground is at rest on average, so the drag takes out only its vibration, which kicks discs off the free surface when the slide is undamped.
        type: [number, "null"]
        exclusiveMinimum: 0.0
        maximum: 1000.0
      periods_per_job:
        description: Periods a DEM job slides (null, the default, every period in one job); a longer run is split into jobs of this many periods, each going on from the state the one before saved, so that each fits dem_run.timeout_min (and a stopped run restarts from its last finished job).
        type: [integer, "null"]
        minimum: 1
        maximum: 40
  dem_run:
    description: How a DEM scene is run (not what it models).
    type: object
    additionalProperties: false
    required: [threads, timeout_min, normal_stress_tolerance]
    properties:
      threads:
        description: OpenMP threads per DEM job.
        type: integer
        minimum: 1
        maximum: 256
      timeout_min:
        description: Wall-clock limit of one DEM job, minutes; a job over it fails with reason "timeout".
        type: number
        exclusiveMinimum: 0.0
        maximum: 10080
      normal_stress_tolerance:
        description: Largest relative drift of the normal stress from its target while shearing before a run fails.
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.5
  fidelity_study:
    description: >-
      The speed-accuracy study (snakemake -j2 fidelity): the reference scenes run over a ladder of
      each knob, the other knobs at the base preset's levels, and at each preset in presets.
    type: object
    additionalProperties: false
    required: [base_preset, direct_shear_normal_stress_kpa, grouser_lambda, ladders, packing_seeds,
               presets, error_budget_relative]
    properties:
      base_preset:
        description: The preset (a key of fidelity_presets) whose levels the knobs not on a ladder keep.
        $ref: "#/$defs/name"
      direct_shear_normal_stress_kpa:
        description: Normal stress of the reference direct-shear scene, kPa.
        type: number
        minimum: 0.1
        maximum: 1000.0
      grouser_lambda:
        description: lambda = h/b of the reference grouser scene (the bed must hold two pitches, as for grouser.lambdas).
        type: number
        exclusiveMinimum: 0.0
        maximum: 10.0
      ladders:
        description: Levels of each knob, coarse to fine; the last level of a ladder is its reference.
        type: object
        additionalProperties: false
        minProperties: 1
        properties:
          radius_scale:
            description: Particle radius scales (fewer discs first).
            type: array
            minItems: 2
            uniqueItems: true
            items: {$ref: "#/$defs/fidelity_preset/properties/radius_scale"}
          shear_speed_m_s:
            description: Shear speeds, m/s (fastest first; the inertial number falls with the speed).
            type: array
            minItems: 2
            uniqueItems: true
            items: {$ref: "#/$defs/fidelity_preset/properties/shear_speed_m_s"}
          local_damping:
            description: Local damping coefficients (most damped first).
            type: array
            minItems: 2
            uniqueItems: true
            items: {$ref: "#/properties/dem_soil/properties/local_damping"}
          timestep_safety:
            description: Time steps as fractions of the critical one (largest first).
            type: array
            minItems: 2
            uniqueItems: true
            items: {$ref: "#/properties/dem_soil/properties/timestep_safety"}
          precision:
            description: Floating-point precision of the DEM engine (Debian's yade-double, yade-longdouble).
            type: array
            minItems: 2
            uniqueItems: true
            items: {type: string, enum: [double, longdouble]}
      packing_seeds:
        description: Packing seeds of the direct-shear replicates at every radius_scale level (the scatter of the peak over seeds).
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0, maximum: 1000000}
      presets:
        description: Presets (keys of fidelity_presets) run as whole points, coarse to fine; the last is their reference.
        type: array
        minItems: 2
        uniqueItems: true
        items: {$ref: "#/$defs/name"}
      error_budget_relative:
        description: Largest accepted relative error of tau_max, tau_res and K_omega against the reference preset; the report names the cheapest preset within it.
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
  convergence:
    description: >-
      The convergence study (snakemake -j2 convergence): direct shear and the grouser scene over a
      ladder of shear speeds and a ladder of damping levels, every rung on every packing seed.
    type: object
    additionalProperties: false
    required: [base_preset, direct_shear_normal_stresses_kpa, grouser_lambdas, shear_ramp_mm,
               direct_shear_record_interval_mm, grouser_record_interval_mm, shear_local_damping,
               shear_speeds_m_s, target_inertial_number,
               target_direct_shear_normal_stresses_kpa, target_grouser_lambdas,
               past_target_direct_shear_normal_stresses_kpa, past_target_grouser_lambdas,
               damping_ladder, damping_ladder_speed_m_s, packing_seeds, extra_packing_seeds,
               extra_seeds_from_speed_m_s]
    properties:
      base_preset:
        description: The preset (a key of fidelity_presets) whose discs, shear distance and record interval every run uses.
        $ref: "#/$defs/name"
      direct_shear_normal_stresses_kpa:
        description: Normal stresses of the direct-shear cases, kPa; null is the grouser scenes' normal stress.
        type: array
        uniqueItems: true
        items:
          oneOf:
            - {type: "null"}
            - {type: number, minimum: 0.1, maximum: 1000.0}
      grouser_lambdas:
        description: lambda = h/b of the grouser cases (the bed must hold two pitches, as for grouser.lambdas).
        type: array
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0.0, maximum: 10.0}
      shear_ramp_mm:
        description: The moving boundary reaches its speed over this much shear, mm (shorter than base_preset's shear distance).
        $ref: "#/properties/dem_soil/properties/shear_ramp_mm"
      direct_shear_record_interval_mm:
        description: Shear displacement between two records of every direct-shear run, mm; null is base_preset's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/$defs/fidelity_preset/properties/record_interval_mm"}
      grouser_record_interval_mm:
        description: Shear displacement between two records of every grouser run, mm; null is base_preset's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/$defs/fidelity_preset/properties/record_interval_mm"}
      shear_local_damping:
        description: Local damping while shearing on the speed ladder (0 = none, below 1).
        $ref: "#/properties/dem_soil/properties/shear_local_damping"
      shear_speeds_m_s:
        description: The speed ladder, m/s, fastest first.
        type: array
        minItems: 2
        uniqueItems: true
        items: {$ref: "#/$defs/fidelity_preset/properties/shear_speed_m_s"}
      target_inertial_number:
        description: A target case's speed ladder stops at its first speed whose inertial number is at or below this (after at least 3 rungs).
        type: number
        minimum: 1.0e-6
        maximum: 1.0
      target_direct_shear_normal_stresses_kpa:
        description: >
          The direct-shear cases (among direct_shear_normal_stresses_kpa; null is the grouser
          scenes' stress) whose speed ladder descends to target_inertial_number; the others run
          the first 3 speeds, where the rate extrapolation covers them (fitted on two, checked on
          the third).
        type: array
        uniqueItems: true
        items:
          oneOf:
            - {type: "null"}
            - {type: number, minimum: 0.1, maximum: 1000.0}
      target_grouser_lambdas:
        description: The grouser cases (among grouser_lambdas) whose speed ladder descends to target_inertial_number; the others run the first 3 speeds.
        type: array
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0.0, maximum: 10.0}
      past_target_direct_shear_normal_stresses_kpa:
        description: Target direct-shear cases (among target_direct_shear_normal_stresses_kpa) whose speed ladder goes one speed past the target, to see whether a figure still moving there levels off.
        type: array
        uniqueItems: true
        items:
          oneOf:
            - {type: "null"}
            - {type: number, minimum: 0.1, maximum: 1000.0}
      past_target_grouser_lambdas:
        description: Target grouser cases (among target_grouser_lambdas) whose speed ladder goes one speed past the target.
        type: array
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0.0, maximum: 10.0}
      damping_ladder:
        description: Local damping levels while shearing, most damped first, at damping_ladder_speed_m_s.
        type: array
        uniqueItems: true
        items: {$ref: "#/properties/dem_soil/properties/shear_local_damping"}
      damping_ladder_speed_m_s:
        description: The shear speed of the damping ladder, m/s.
        $ref: "#/$defs/fidelity_preset/properties/shear_speed_m_s"
      packing_seeds:
        description: Packing seeds; every rung runs on each (at least 3 for a scatter).
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0, maximum: 1000000}
      extra_packing_seeds:
        description: >-
          More packing seeds (none of packing_seeds) for the speed ladder's rungs at or below
          extra_seeds_from_speed_m_s: the preset check holds every rung to its case's slowest
          rung's seed scatter, which three seeds estimate poorly. Adding one reruns only its runs.
        type: array
        uniqueItems: true
        items: {type: integer, minimum: 0, maximum: 1000000}
      extra_seeds_from_speed_m_s:
        description: The speed ladder's rungs at or below this speed, m/s, run on extra_packing_seeds too; null with no extra seeds.
        oneOf:
          - {type: "null"}
          - {$ref: "#/$defs/fidelity_preset/properties/shear_speed_m_s"}

  scale_transfer:
    description: >-
      The scale transfer (snakemake -j2 scale_transfer): the grouser scene at one lambda with
      the grouser height scaled at the same discs, and the first height on a deeper bed.
    type: object
    additionalProperties: false
    required: [grouser_lambda, grouser_scales, deep_bed_factor, fidelity, record_interval_mm,
               shear_speed_m_s, shear_local_damping, shear_ramp_mm, packing_seeds]
    properties:
      grouser_lambda:
        description: lambda = h/b of the scaled scenes (the bed must hold two pitches, as for grouser.lambdas).
        type: number
        exclusiveMinimum: 0.0
        maximum: 10.0
      grouser_scales:
        description: Grouser heights over grouser.model_height_mm, each scaling every length of the scene (1 is the model's own scene).
        type: array
        minItems: 2
        uniqueItems: true
        items: {type: number, minimum: 0.25, maximum: 10.0}
      deep_bed_factor:
        description: The first height's scene again on a bed this many times deeper (more than 1).
        type: number
        exclusiveMinimum: 1.0
        maximum: 5.0
      fidelity:
        description: The preset (a key of fidelity_presets) whose discs, shear distance and record interval every run uses; null is the study's fidelity.
        oneOf:
          - {type: "null"}
          - {$ref: "#/$defs/name"}
      record_interval_mm:
        description: Shear displacement between two records at every height, mm; null is the fidelity's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/$defs/fidelity_preset/properties/record_interval_mm"}
      shear_speed_m_s:
        description: The shear speed at the first height, m/s; null is the fidelity's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/$defs/fidelity_preset/properties/shear_speed_m_s"}
      shear_local_damping:
        description: Local damping while shearing; null is dem_soil's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/properties/dem_soil/properties/shear_local_damping"}
      shear_ramp_mm:
        description: The ramp at the first height, mm (scaled with the height); null is dem_soil's.
        oneOf:
          - {type: "null"}
          - {$ref: "#/properties/dem_soil/properties/shear_ramp_mm"}
      packing_seeds:
        description: Packing seeds; every scene runs on each (at least 2 for a scatter).
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0, maximum: 1000000}

  operating_strength:
    description: >-
      The strength where the vehicle works (snakemake -j2 operating_strength): direct shear at the
      grouser scenes' normal stress and a little above, on more seeds, against the target.
    type: object
    additionalProperties: false
    required: [normal_stresses_kpa, packing_seeds, fidelity, shear_speed_m_s, shear_local_damping,
               shear_ramp_mm]
    properties:
      normal_stresses_kpa:
        description: Normal stresses, kPa; null is the grouser scenes' normal stress.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          oneOf:
            - {type: "null"}
            - {type: number, minimum: 0.1, maximum: 1000.0}
      packing_seeds:
        description: Packing seeds; every stress runs on each (at least 5 for the issue's scatter).
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0, maximum: 1000000}
      fidelity: {$ref: "#/properties/scale_transfer/properties/fidelity"}
      shear_speed_m_s: {$ref: "#/properties/scale_transfer/properties/shear_speed_m_s"}
      shear_local_damping: {$ref: "#/properties/scale_transfer/properties/shear_local_damping"}
      shear_ramp_mm: {$ref: "#/properties/scale_transfer/properties/shear_ramp_mm"}

  calibrate:
    description: >-
      Automatic calibration of the DEM micro-parameters (snakemake -j2 calibrate): a search on the
      c and phi errors (calibrate.search), explored on a cheap fidelity and confirmed at the study's.
    type: object
    additionalProperties: false
    required: [parameters, explore_fidelity, confirm_fidelity, explore_trials, confirm_candidates,
               confirm_trials, finite_difference_step, cohesion_tolerance, friction_angle_tolerance_deg,
               use_calibrated, parallel_runs]
    properties:
      parameters:
        description: The dem_soil keys searched, each with its [lower, upper] bounds in the key's unit.
        type: object
        minProperties: 1
        propertyNames:
          enum: [bond_strength_kpa, contact_friction, rolling_stiffness, rolling_friction, young_modulus_mpa]
        additionalProperties:
          type: array
          minItems: 2
          maxItems: 2
          items: {type: number}
      explore_fidelity:
        description: Fidelity preset of the exploring trials (a key of fidelity_presets; cheap).
        $ref: "#/$defs/name"
      confirm_fidelity:
        description: Fidelity preset of the confirming trials; null for the study's fidelity.
        anyOf: [{$ref: "#/$defs/name"}, {type: "null"}]
      explore_trials:
        description: Budget of parameter sets explored (each runs every normal stress on every packing seed).
        type: integer
        minimum: 1
        maximum: 500
      confirm_candidates:
        description: How many of the best explored sets run at the confirm fidelity.
        type: integer
        minimum: 1
        maximum: 20
      confirm_trials:
        description: Budget of parameter sets at the confirm fidelity, candidates included (the rest refine the best).
        type: integer
        minimum: 1
        maximum: 100
      finite_difference_step:
        description: Step of the finite-difference Jacobian in the unit cube of the bounds (wide, to see through the packing scatter).
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.5
      cohesion_tolerance:
        description: Goal of the calibration, relative error of c.
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
      friction_angle_tolerance_deg:
        description: Goal of the calibration, error of phi in degrees.
        type: number
        exclusiveMinimum: 0.0
        maximum: 10.0
      parallel_runs:
        description: DEM runs of a trial at once, the calibrate job's threads (locally capped by --cores; on a cluster the CPUs it asks for).
        type: integer
        minimum: 1
        maximum: 256
      packing_seeds:
        description: >-
          Seeds of the packings a trial runs at every normal stress; null for direct_shear.packing_seeds.
          More seeds resolve c and phi more finely (their standard errors fall as one over the square root
          of the runs); a calibration whose seeds changed must start anew (move its trials.csv away).
        type: [array, "null"]
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
      normal_stresses_kpa:
        description: >-
          Normal stresses a trial shears at, kPa (at least two; null in the list is the grouser scenes'
          normal stress, where the vehicle works); absent or null for direct_shear.normal_stresses_kpa.
          A calibration whose stresses changed starts anew (its trials are of another scene).
        oneOf:
          - {type: "null"}
          - type: array
            minItems: 2
            uniqueItems: true
            items:
              oneOf:
                - {type: "null"}
                - {type: number, minimum: 0.1, maximum: 1000.0}
      search:
        description: >-
          How the next trial is chosen: trust_region (scipy's least squares, finite-difference
          Jacobians) or gaussian_process (a Gaussian-process model of c and phi over the bounds
          from every trial so far; the confirm stage's model departs from the explore stage's).
          Absent: trust_region.
        enum: [trust_region, gaussian_process]
      resolve_runs:
        description: >-
          DEM runs the resolve stage may add to the best confirmed set (0: no resolve stage). It runs
          that set on further packings at every normal stress, pooling their peaks with its own, until
          the standard errors of c and phi are half the tolerances, so that its verdict (within the
          goal or not) stands at two standard errors; about 200 at standard fidelity (docs/calibration.md, "Resolve stage").
        type: integer
        minimum: 0
        maximum: 10000
      use_calibrated:
        description: When results/calibrate/calibrated_dem_soil.yaml exists, the study uses its dem_soil values instead of the config's.
        type: boolean
