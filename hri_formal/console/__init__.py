"""The operator console: a person supervises a mission in a browser (thesis section 4.4).

:mod:`.server` (the web server and its HTTP API), :mod:`.runner` (the mission in a worker
thread), :mod:`.operator` (the :class:`~hri_formal.mission.operator.Operator` answered
over the API), :mod:`.paths` (the check of a drawn path), :mod:`.api` (request bodies),
:mod:`.access` (token and the one operator), :mod:`.view` (what the page shows). The page
itself is plain HTML, CSS and JavaScript in ``static/``.
"""

from hri_formal.console.operator import ConsoleOperator
from hri_formal.console.paths import check_drawn_path

__all__ = ["ConsoleOperator", "check_drawn_path"]
