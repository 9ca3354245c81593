# gaitc's own CHAMP-style gait parameters (flat ROS parameters)
knee_orientation : "><"   # a quoted value with a '#': "a#b" stays whole
swing_height : 0.05
stance_duration : 0.35
nominal_height : 0.25
