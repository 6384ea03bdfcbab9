"""emacorr.update: sensitivity-based FE model updating of the housing.

* :mod:`~emacorr.update.parameters` -- updating parameters: TOML key paths with bounds, applied to a
  :class:`~emacorr.fe.HousingConfig`
* :mod:`~emacorr.update.responses` -- paired frequencies and 1 - MAC, pairs re-established by MAC
* :mod:`~emacorr.update.sensitivities` -- dK/dp, dM/dp from the element routines; eigenvalue and
  shape (Nelson / modal expansion) derivatives
* :mod:`~emacorr.update.estimator` -- Bayesian-regularised Gauss-Newton / Levenberg-Marquardt
  with bounds (:func:`update`)
* :mod:`~emacorr.update.configfile` -- the updated housing TOML

Method, assumptions and limits: docs/update.md.
"""

from .estimator import UpdateResult, update
from .parameters import KINDS, Parameter, apply, make_parameter, parse_parameter
from .responses import Responses, ResponseWeights, evaluate
from .sensitivities import eigenvalue_derivatives, mac_derivative, matrix_derivatives, shape_derivatives

__all__ = [
    "KINDS",
    "Parameter",
    "ResponseWeights",
    "Responses",
    "UpdateResult",
    "apply",
    "eigenvalue_derivatives",
    "evaluate",
    "mac_derivative",
    "make_parameter",
    "matrix_derivatives",
    "parse_parameter",
    "shape_derivatives",
    "update",
]
