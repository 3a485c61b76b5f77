"""ur5.se3: exp, log, adjoint, inv, hat and vee against independent formulas written here (a
Taylor series of the matrix exponential, the cross product, the conjugation g xi^ g^-1), one
item and batched, and their refusals of bad input."""

import math

import numpy as np
import pytest

import ur5
from ur5 import se3

RNG = np.random.default_rng(7)


def skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def twist_matrix(xi):
    m = np.zeros((4, 4))
    m[:3, :3] = skew(xi[3:])
    m[:3, 3] = xi[:3]
    return m


def expm_series(a, terms=40):
    """The matrix exponential by its Taylor series, scaled and squared (independent of ur5)."""
    k = max(0, int(math.ceil(math.log2(max(np.abs(a).sum(), 1.0)))) + 1)
    a = a / 2**k
    out, term = np.eye(len(a)), np.eye(len(a))
    for i in range(1, terms):
        term = term @ a / i
        out = out + term
    for _ in range(k):
        out = out @ out
    return out


def random_twists(n, max_angle=3.0):
    xi = RNG.uniform(-1.0, 1.0, (n, 6))
    w = xi[:, 3:]
    w *= (RNG.uniform(0.0, max_angle, n) / np.linalg.norm(w, axis=1))[:, None]
    return xi


def test_exp_is_the_matrix_exponential_of_hat():
    for xi in random_twists(200):
        assert np.allclose(se3.exp(xi), expm_series(twist_matrix(xi)), atol=1e-12)


def test_log_inverts_exp_for_angles_below_pi():
    xi = random_twists(500, max_angle=3.1)
    assert np.allclose(se3.log(se3.exp(xi)), xi, atol=1e-10)
    assert np.allclose(se3.exp(se3.log(se3.exp(xi))), se3.exp(xi), atol=1e-12)


def test_the_rotation_angle_of_log_is_at_most_pi():
    g = se3.exp(random_twists(300, max_angle=12.0))
    assert np.all(np.linalg.norm(se3.log(g)[:, 3:], axis=1) <= math.pi + 1e-12)
    assert np.allclose(se3.exp(se3.log(g)), g, atol=1e-11)


def test_adjoint_conjugates_twists():
    g = se3.exp(random_twists(100))
    xi = RNG.normal(size=(100, 6))
    moved = np.einsum("nij,nj->ni", se3.adjoint(g), xi)
    for k in range(100):
        assert np.allclose(
            se3.hat(moved[k]), g[k] @ twist_matrix(xi[k]) @ np.linalg.inv(g[k]), atol=1e-12
        )


def test_inv_is_the_inverse():
    g = se3.exp(random_twists(100))
    assert np.allclose(se3.inv(g) @ g, np.eye(4), atol=1e-14)
    assert np.allclose(se3.inv(g), np.linalg.inv(g), atol=1e-13)


def test_hat_and_vee():
    w, x = RNG.normal(size=(50, 3)), RNG.normal(size=(50, 3))
    assert np.allclose(np.einsum("nij,nj->ni", se3.hat(w), x), np.cross(w, x), atol=1e-15)
    assert np.array_equal(se3.vee(se3.hat(w)), w)
    xi = RNG.normal(size=(50, 6))
    assert np.array_equal(se3.hat(xi), np.array([twist_matrix(x) for x in xi]))
    assert np.array_equal(se3.vee(se3.hat(xi)), xi)


@pytest.mark.parametrize(
    "f,item",
    [
        (se3.exp, lambda: random_twists(1)[0]),
        (se3.log, lambda: se3.exp(random_twists(1)[0])),
        (se3.adjoint, lambda: se3.exp(random_twists(1)[0])),
        (se3.inv, lambda: se3.exp(random_twists(1)[0])),
        (se3.hat, lambda: RNG.normal(size=6)),
        (se3.hat, lambda: RNG.normal(size=3)),
        (se3.vee, lambda: twist_matrix(RNG.normal(size=6))),
    ],
)
def test_a_batch_equals_its_items(f, item):
    items = np.array([item() for _ in range(7)])
    batch = f(items)
    assert batch.shape[0] == 7
    for k in range(7):
        assert np.array_equal(batch[k], f(items[k]))
    assert f(items[:0]).shape[0] == 0


def test_twist_order_is_linear_first():
    g = se3.exp([0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert np.array_equal(g[:3, 3], [0.5, 0.0, 0.0]) and np.array_equal(g[:3, :3], np.eye(3))


@pytest.mark.parametrize(
    "call,message",
    [
        (lambda: se3.exp(np.ones(5)), "xi: expected shape (6,) or (N, 6), got (5,)"),
        (lambda: se3.exp([0, 0, 0, 0, np.nan, 0]), "xi: entry 4 is NaN"),
        (lambda: se3.exp(np.array([np.zeros(6), [0, np.inf, 0, 0, 0, 0]])), "xi[1]: entry 1 is inf"),
        (lambda: se3.log(np.ones((4, 4))), "g: last row"),
        (lambda: se3.log(np.array([np.eye(4), 2 * np.eye(4)])), "g[1]:"),
        (lambda: se3.adjoint(np.eye(3)), "g: expected shape (4, 4) or (N, 4, 4), got (3, 3)"),
        (lambda: se3.inv("text"), "g:"),
        (lambda: se3.hat(np.ones(4)), "x: expected shape (3,), (6,), (N, 3) or (N, 6)"),
        (lambda: se3.vee(np.ones((2, 2))), "m: expected shape (3, 3), (4, 4)"),
        (lambda: se3.exp(np.ones(6, dtype=complex)), "xi: expected real numbers"),
        (lambda: se3.exp([0, 0, 0, 1e200, 0, 0]), "xi:"),
    ],
)
def test_bad_input_raises_ur5_error_naming_the_argument(call, message):
    with pytest.raises(ur5.Ur5Error) as raised:
        call()
    assert str(raised.value).startswith(message), str(raised.value)
