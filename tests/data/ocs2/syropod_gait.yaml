# gaitc's own Syropod-style gait parameters
syropod:
  gait_parameters:
    # a tripod: AR CR BL together, then AL BR CL
    tri:
      stance_phase: 2
      swing_phase: 2
      phase_offset: 2
      offset_multiplier: {AR: 0, BR: 1, CR: 0, CL: 1, BL: 0, AL: 1}

    # a ripple with an odd stance_phase (stance_end = int(5 * 0.5) = 2 units)
    ripple:
      stance_phase: 5
      swing_phase: 1
      phase_offset: 1
      offset_multiplier: {AR: 0, BR: 2, CR: 4, CL: 1, BL: 3, AL: 5}
