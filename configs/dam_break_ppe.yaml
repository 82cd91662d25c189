# Projection-MPS (PPE) dam break of Martin & Moyce (1952): the scene of configs/dam_break_wc.yaml
# (square-base column, n^2 = 2, a = 2.25 in = 0.05715 m, 20 particles across) with the pressure
# Poisson equation solved by incomplete-Cholesky CG, the factor kept across steps. Comparison with
# WC-MPS and the other solvers: docs/ppe.md.
scene:
  name: dam_break
  dim: 2
  spacing: 0.0028575          # a / 20 [m]
  column_width: 0.05715       # a [m]
  column_height: 0.1143       # 2a [m]
  tank_length: 0.40005        # 7a [m]
  tank_height: 0.2286         # 4a [m]
fluid:
  density: 1000.0
  gravity: 9.81
viscosity:
  model: newtonian
  mu: 1.0e-3
kernel:
  name: spiky
  re: 2.1
  re_laplacian: 3.1
pressure:
  solver: ppe
  # shared by both solvers (also used with --set pressure.solver=eos):
  beta: 0.97                  # free surface: n* < beta n0 -> p = 0 (Koshizuka & Oka 1996)
  surface_asymmetry: 0.2      # ... or n* < n0 and |sum r_ij w|/(n0 l0) > 0.2 (as the eos solver)
  clip_negative: true
  ppe:                        # read only with solver ppe (--set pressure.solver=eos ignores it)
    source: number_density    # gamma (n* - n0)/(n0 dt^2)
    relaxation: 0.5           # gamma (Koshizuka-lab sample: 0.2; see docs/ppe.md)
    compressibility: 4.5e-10  # alpha [Pa-1]
    gravity_dt: 0.03          # default dt_max = min(l0/U, 0.03 sqrt(l0/g)) = 5.2e-4 s here
    preconditioner: ic_reuse  # incomplete-Cholesky CG in numba, the factor kept across steps and
                              # rebuilt when the iterations rise 1.5x (jacobi: the robust fallback)
    ic_omega: 0.97            # relaxed modified IC(0)
    cg_backend: scipy         # for jacobi and none: scipy.sparse.linalg.cg (numba: the same CG compiled)
    tolerance: 1.0e-8
    maxiter: 5000
    initial_guess: previous
    clipped_step: reuse       # the step shortened to land on a frame reuses the last pressure
stabilisation:
  gradient: difference        # p_j - p_hat_i (Koshizuka et al. 1998)
  artificial_viscosity: 0.1   # as configs/dam_break_wc.yaml (damps the rest-state noise, docs/ppe.md)
  collision:
    enabled: false            # Koshizuka et al.'s pair collision (tests/test_ppe.py shows its effect)
time:
  end: 0.54                   # T = t sqrt(2 g / a) = 10
  courant: 0.1                # no acoustic limit: dt from CFL / viscous / dt_max
  # 0.1, not 0.2: dt convergence (20 across, T <= 3). At 0.2, dt = 4.0-5.1e-4 s
  # (dt_max until T = 1.5) and halving it moves the front 0.028 a forward on average, more
  # than the scatter from a 1 % change of dt: RMS(Z) 0.124 -> 0.104. From 0.1 to 0.05 the front
  # moves 1.2 % of Z at most (RMS 0.012 a), within that scatter (0.024 a): converged in dt.
  # RMS(Z) over courant 0.098-0.102: 0.107 +- 0.003; WC-MPS over 0.196-0.204: 0.108 +- 0.005
  # (a tie). 40 across: 0.094 +- 0.001 against WC 0.092; there 0.2 is on the stability edge
  # (0.202 fails, n/n0 1.22 at t = 0.08 s). Much smaller steps do not converge: at a uniform
  # dt of 3.2e-5 s (20 across) the number-density source makes the pressure noisy, RMS 0.16.
output:
  path: dam_break_ppe.nc
  every: 0.005
