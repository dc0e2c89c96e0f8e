"""The learner's table file without ROS: loaded with the terrain, saved on request and shutdown.

:class:`TableStore` holds one table path (the ``table`` parameter).  The tables are loaded
once the terrain is in (they are checked against its model's discretisation and action
set), and saved atomically (:func:`hexapod_learner.tables.save_tables`).  A file that is
refused when it loads (corrupt, another model's, not a table at all) is left as it is, and
the shutdown save does not write over it; a save on request still may, since it is asked
for.  A change of path is a new store.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hexapod_msgs_py.node_tools import LogFn, no_log
from hexapod_planner.model import WalkingModel
from .factory import load_policy_tables, save_policy_tables
from .policy import policy_tables, TablePolicy
from .tables import check_table_file, TableError


def check_table_path(path: str, model: WalkingModel | None) -> None:
    """Raise ValueError for a table path the store must not use (a folder, a foreign file)."""
    check_table_file(path, discretisation=model.discretisation if model is not None else None,
                     actions=model.actions if model is not None else None)


def table_entries(policy: Any) -> int:
    """Return how many entries a policy's tables hold (0 for a policy without tables)."""
    return sum(len(t) for t in policy_tables(policy).values())


class TableStore:
    """One table file: where the tables come from and where they go."""

    def __init__(self, path: str, *, log: LogFn = no_log) -> None:
        """Bind the path ('' = no file: nothing is loaded or saved)."""
        self.path = path
        self.log = log
        #: False once the file was refused: the shutdown save must not write over it.
        self.save_allowed = True

    def source(self, policy: Any) -> str:
        """Return where the tables of ``policy`` come from, for the start-up log line."""
        if not isinstance(policy, TablePolicy):
            return 'no tables (the method needs none)'
        if not self.path:
            return 'tables start empty (no table file set, nothing will be saved)'
        if Path(self.path).exists():
            return f'tables from {self.path} (loaded once the terrain is in)'
        return f'tables start empty ({self.path} does not exist yet; saved there on shutdown)'

    def load(self, policy: Any, model: WalkingModel | None) -> None:
        """Load the file into ``policy`` if there is one and a model; a refused file is kept."""
        if not self.path or not Path(self.path).exists() or model is None:
            return
        try:
            loaded = load_policy_tables(self.path, policy, model)
        except (TableError, ValueError) as error:
            self.save_allowed = False
            self.log('error', f'table file refused, starting with empty tables; the file is '
                              f'left as it is and will not be overwritten: {error}')
            return
        entries = sum(len(t) for t in loaded.tables.values())
        self.log('info', f'loaded {entries} table entries from {self.path}')

    def save(self, policy: Any, model: WalkingModel | None) -> str:
        """Save the tables of ``policy``; return '' or the reason nothing was saved."""
        if not self.path:
            return 'no table path set (parameter table)'
        if not isinstance(policy, TablePolicy):
            return f'method {policy.name} has no tables'
        if model is None:
            return 'no terrain yet: the tables are saved with the model they were learnt on'
        try:
            save_policy_tables(self.path, policy, model, meta={'node': 'learner_node'})
        except (OSError, ValueError) as error:
            return f'could not save {self.path}: {error}'
        self.save_allowed = True
        return ''

    def save_on_shutdown(self, policy: Any, model: WalkingModel | None) -> str:
        """Save unless the file was refused; return the line saying so ('' = nothing saved).

        Why nothing was saved is logged here; the success line is the caller's to log (a
        node's own logger is gone after Ctrl-C).
        """
        if not self.path or not isinstance(policy, TablePolicy):
            return ''
        if not self.save_allowed:
            self.log('warning', 'not saving on shutdown: the table file was refused at start')
            return ''
        reason = self.save(policy, model)
        if reason:
            self.log('error', reason)
            return ''
        return f'saved {table_entries(policy)} table entries to {self.path} on shutdown'
