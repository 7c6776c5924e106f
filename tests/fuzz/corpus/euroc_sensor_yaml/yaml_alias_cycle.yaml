camera_model: pinhole
T_BS: &a [*a]
