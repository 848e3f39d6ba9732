"""simulate.equilibrium.newton_equilibrium on small systems with closed-form answers."""

import numpy as np

from onboard.simulate.equilibrium import newton_equilibrium


class _System:
    """Duck-typed stand-in for codegen.rhs.System: rhs(t, x, u, p) and its Jacobian."""

    def __init__(self, rhs, jacobian, nx):
        self.rhs, self.jacobian = rhs, jacobian
        self.state_initial = np.zeros(nx)
        self.nu = 0


def test_linear_rhs_is_solved_and_the_other_states_kept():
    # rhs = A x + b on states 0, 1 (state 2 is excluded, e.g. the spin angle): the root is
    # -A^-1 b in closed form; Newton is exact for a linear rhs (round-off: 1e-12 relative)
    a = np.array([[-3.0, 1.0, 0.0], [2.0, -5.0, 0.0], [0.0, 0.0, 0.0]])
    b = np.array([1.0, -4.0, 7.0])
    system = _System(lambda t, x, u, p: a @ x + b, lambda t, x, u, p: a, 3)
    x0 = np.array([0.0, 0.0, 0.25])
    x, residual, converged = newton_equilibrium(system, [], [0, 1], x0=x0)
    assert converged
    np.testing.assert_allclose(x[:2], -np.linalg.solve(a[:2, :2], b[:2]), rtol=1e-12)
    assert x[2] == 0.25                 # not in keep: left as given
    assert residual <= 1e-9 * 4.0       # the test relative to the start's max |rhs| = 4


def test_quadratic_converges_to_the_root_and_no_root_is_reported():
    # rhs = x^2 - 2 from x0 = 1: Newton converges to sqrt(2) (quadratic convergence, the
    # tolerance 1e-9 relative to |rhs(x0)| = 1 gives |x - sqrt 2| < 1e-9 / (2 sqrt 2))
    system = _System(lambda t, x, u, p: x**2 - 2.0, lambda t, x, u, p: np.diag(2.0 * x), 1)
    x, residual, converged = newton_equilibrium(system, [], [0], x0=[1.0])
    assert converged and abs(x[0] - np.sqrt(2.0)) < 1e-9
    # rhs = x^2 + 1 has no real root: not converged after max_iterations, residual >= 1
    system = _System(lambda t, x, u, p: x**2 + 1.0, lambda t, x, u, p: np.diag(2.0 * x), 1)
    x, residual, converged = newton_equilibrium(system, [], [0], x0=[0.5], max_iterations=25)
    assert not converged and residual >= 1.0
