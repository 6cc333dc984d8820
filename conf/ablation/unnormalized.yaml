# Fig. 11: r = 0.5 r_I* + 0.5 r_P + r_R + r_T (nominal imitation, no survival penalty).
name: unnormalized
imitation_weight: 0.5
performance_weight: 0.5
normalize_imitation: false
