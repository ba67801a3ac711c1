#!/usr/bin/env python3
"""Write huppert.csv: Huppert's (1982) similarity profile at t0 = 1 (V = 1, alpha = 1), the
exact solution of validation/REPORT.md section 1 (the formula of src/validation/huppert.rs), as a `deposit.profile` for the figure-2
scene (docs/results.md, "Rigid bed: why the steps grow with N": a rigid-bed current without the triangle's waiting time).

    python3 huppert_profile.py [OUT.csv]

It rounds eta_f to 0.931074, so the profile is 3e-7 off the library's (`Huppert::new(1.0,
1.0)`), and the step counts of docs/results.md are those of this file: from the library's profile
the rigid-bed run takes 551 / 1 119 steps at N = 250 / 2000 against 561 / 1 127 (at bbc9f13).
"""
import sys

import numpy as np

V, alpha, t = 1.0, 1.0, 1.0
eta_f = 0.931074
x_f = eta_f * (alpha * V**3 * t) ** 0.2
x = np.linspace(-x_f, x_f, 40001)
eta = x / (alpha * V**3 * t) ** 0.2
h = (V**2 / (alpha * t)) ** 0.2 * (3 / 10) ** (1 / 3) * np.clip(eta_f**2 - eta**2, 0, None) ** (1 / 3)
np.savetxt(sys.argv[1] if len(sys.argv) > 1 else "huppert.csv", np.c_[x, h], delimiter=",", fmt="%.10e")
