"""Linear temporal logic: syntax, parser, lasso evaluator and the thesis's patterns."""

from hri_formal.ltl.ast import *  # noqa: F403
from hri_formal.ltl.ast import __all__ as _ast_all
from hri_formal.ltl.evaluator import *  # noqa: F403
from hri_formal.ltl.evaluator import __all__ as _eval_all
from hri_formal.ltl.parser import *  # noqa: F403
from hri_formal.ltl.parser import __all__ as _parser_all
from hri_formal.ltl.patterns import *  # noqa: F403
from hri_formal.ltl.patterns import __all__ as _patterns_all

__all__ = [*_ast_all, *_eval_all, *_parser_all, *_patterns_all]
