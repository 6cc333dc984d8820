# eq. 1: r = 0.5 r_I + 0.5 r_P + r_R + r_T, r_I normalized (eq. 3).
name: none
imitation_weight: 0.5
performance_weight: 0.5
normalize_imitation: true
