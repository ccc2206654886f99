"""Adds every installed ``arl.conf`` entry point to Hydra's config search path.

A third-party package that ships ``conf/objective/my_objective.yaml`` and declares
``[project.entry-points."arl.conf"] my_pkg = "my_pkg.conf"`` is then usable as
``arl-train objective=my_objective`` with no change to arl.
"""

from hydra.core.config_search_path import ConfigSearchPath
from hydra.plugins.search_path_plugin import SearchPathPlugin


class ARLSearchPathPlugin(SearchPathPlugin):
    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        from arl.registry import registry

        conf = registry("conf")
        for name in conf.names():
            search_path.append(provider=f"arl-plugin-{name}", path=f"pkg://{conf.entries()[name].value}")
