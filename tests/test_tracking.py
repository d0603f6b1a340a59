"""Branch tracking (wingaero.tracking): following one eigenpair."""
import numpy as np

from wingaero.tracking import follow


def test_followed_eigenpair_is_the_eigenproblem_s_nearest():
    """Rayleigh-quotient iteration from a perturbed eigenvector settles on the eigenpair numpy finds."""
    rng = np.random.default_rng(3)
    C = rng.normal(size=(12, 12)) + 1j * rng.normal(size=(12, 12))
    mu, vec = np.linalg.eig(C)
    i = int(np.argmax(np.abs(mu)))
    start = vec[:, i] + 0.05 * (rng.normal(size=12) + 1j * rng.normal(size=12))
    found, x = follow(C, mu[i] * (1 + 0.01), start / np.linalg.norm(start))
    assert abs(found / mu[i] - 1) < 1e-12
    assert np.linalg.norm(C @ x - found * x) < 1e-10 * np.linalg.norm(C)
