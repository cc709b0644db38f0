"""Learning core of "Learning to Place New Objects" (Jiang et al.): the classic SVM (Eq. 1) and
the shared-sparsity multi-task SVM (Eq. 2), with a fast certified ADMM solver (its reference,
the QP written out and solved by PIQP, is the test oracle ``tests/shared_qp_reference.py``). Pure functions on numpy arrays; errors are :class:`LearningError`.
"""

from placebot.learning.errors import LearningError
from placebot.learning.objective import shared_objective, svm_objective
from placebot.learning.result import SharedResult
from placebot.learning.shared_fast import solve_shared_fast
from placebot.learning.svm import SvmResult, train_independent, train_joint, train_svm

__all__ = [
    "LearningError",
    "SharedResult",
    "SvmResult",
    "shared_objective",
    "solve_shared_fast",
    "svm_objective",
    "train_independent",
    "train_joint",
    "train_svm",
]
