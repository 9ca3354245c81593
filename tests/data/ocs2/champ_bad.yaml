swing_height : 0.05
stance_duration  0.35
