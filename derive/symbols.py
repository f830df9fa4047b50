"""The model's symbols, shared by every derivation and by the printed registry.

Names follow the paper (Naik & Singru 2011) with two renamings that the
paper's own reuse of letters forces:

* the eigenvalue of Eq. (9) and of "λ² + Pλ + Q = 0" is ``mu`` (μ), because
  λ is already the cubic stiffness;
* the Cramer determinants of Eq. (12) are ``Delta``, ``Delta1``, ``Delta2``,
  because D1, D2 are the Melnikov integrals of Section 4.

The feedback sign ``sfb`` (±1) multiplies the control force,
U = sfb·(b1 y(t−τ) + b2 ẏ(t−τ)); Eq. (5) as printed has sfb = +1.
"""

import sympy as sp

# --- Section 2, physical (dimensional) quantities -------------------------
M = sp.Symbol("M", positive=True)            # body mass, kg
k1 = sp.Symbol("k_1", positive=True)         # suspension stiffness, N/m
k2 = sp.Symbol("k_2", real=True)             # cubic stiffness, N/m^3
C1 = sp.Symbol("C_1", real=True)             # linear damping, N s/m
C2 = sp.Symbol("C_2", real=True)             # cubic damping, N s^3/m^3
A = sp.Symbol("A", real=True)                # road amplitude, m
Omega0 = sp.Symbol("Omega_0", positive=True)  # road frequency, rad/s
T = sp.Symbol("T", real=True)                # dimensional time, s
omega = sp.Symbol("omega", positive=True)    # natural frequency sqrt(k1/M)
B1, B2, B3 = sp.symbols("B_1 B_2 B_3", real=True)
Kp = sp.Symbol("K_p", real=True)             # physical controller: displacement gain, N/m
Kd = sp.Symbol("K_d", real=True)             # physical controller: velocity gain, N s/m
Td = sp.Symbol("T_d", nonnegative=True)      # physical controller: delay, s

# --- dimensionless model, Eqs. (3)-(8) ------------------------------------
t = sp.Symbol("t", real=True)                # dimensionless time s = omega T
lam = sp.Symbol("lambda", real=True)         # cubic stiffness k2/k1
alpha = sp.Symbol("alpha", real=True)        # linear damping
beta = sp.Symbol("beta", real=True)          # cubic damping
gamma = sp.Symbol("gamma", real=True)        # beta/alpha, Eq. (6)
eps = sp.Symbol("epsilon", real=True)        # book-keeping, "let eps = alpha"
f = sp.Symbol("f", real=True)                # F0/alpha, Eq. (6)
Omega = sp.Symbol("Omega", positive=True)    # forcing frequency Omega0/omega
F0 = sp.Symbol("F_0", real=True)             # forcing amplitude
b1, b2 = sp.symbols("b_1 b_2", real=True)    # feedback gains
tau = sp.Symbol("tau", nonnegative=True)     # delay
sfb = sp.Symbol("s_fb", real=True)           # feedback sign, +1 as printed

# states: current and delayed
y1, y2 = sp.symbols("y_1 y_2", real=True)
y1d, y2d = sp.symbols("y_1tau y_2tau", real=True)

# --- Section 3 -----------------------------------------------------------
mu = sp.Symbol("mu")                         # characteristic root (paper: λ)
s = sp.Symbol("s", real=True)                # crossing frequency, mu = i s
Delta, Delta1, Delta2 = sp.symbols("Delta Delta_1 Delta_2", real=True)

# --- Section 4 -----------------------------------------------------------
t0 = sp.Symbol("t_0", real=True)
D1, D2 = sp.symbols("D_1 D_2", real=True)    # Melnikov integrals

# --- Section 5 -----------------------------------------------------------
T0, T1 = sp.symbols("T_0 T_1", real=True)
sigma = sp.Symbol("sigma", real=True)        # detuning
r0 = sp.Symbol("r_0", nonnegative=True)      # steady amplitude
r = sp.Symbol("r", nonnegative=True)         # amplitude (slow flow)
theta = sp.Symbol("theta", real=True)
Phi = sp.Symbol("Phi", real=True)
ae = sp.Symbol("a_e", real=True)
sigma_e = sp.Symbol("sigma_e", real=True)
Lambda = sp.Symbol("Lambda", real=True)      # particular amplitude, Eq. (28)
rc = sp.Symbol("r_c", nonnegative=True)
Fc = sp.Symbol("F_critical", real=True)
P, Q = sp.symbols("P Q", real=True)
