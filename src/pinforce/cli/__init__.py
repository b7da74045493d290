"""The command line (:mod:`pinforce.cli.main`) and its exit statuses (:mod:`pinforce.cli.exits`)."""

from pinforce.cli.arguments import add_run_arguments
from pinforce.cli.exits import exit_status, guard
from pinforce.cli.main import interactive, main, overrides

__all__ = ["add_run_arguments", "exit_status", "guard", "interactive", "main", "overrides"]
