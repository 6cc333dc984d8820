# Fig. 11: r = 0 r_I + 1 r_P + r_R + r_T.
name: no_imitation
imitation_weight: 0.0
performance_weight: 1.0
normalize_imitation: true
