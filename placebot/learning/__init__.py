"""Learning core of "Learning to Place New Objects" (Jiang et al.): the classic SVM (Eq. 1) and
the shared-sparsity multi-task SVM (Eq. 2), with a reference QP solver (PIQP) and a fast
certified ADMM solver. Pure functions on numpy arrays; errors are :class:`LearningError`.
"""

from placebot.learning.errors import LearningError
from placebot.learning.objective import shared_objective, svm_objective
from placebot.learning.result import SharedResult
from placebot.learning.shared_fast import solve_shared_fast
from placebot.learning.shared_qp import solve_shared_qp
from placebot.learning.svm import SvmResult, train_independent, train_joint, train_svm

__all__ = [
    "LearningError",
    "SharedResult",
    "SvmResult",
    "shared_objective",
    "solve_shared_fast",
    "solve_shared_qp",
    "svm_objective",
    "train_independent",
    "train_joint",
    "train_svm",
]
