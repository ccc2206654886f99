"""The plugin test kit: arl's registry-driven tests, for any installed plugin package.

Every test here is parametrised by the registries, never by a plugin's name: a plugin is
tested by being installed. Run it on your own package's plugins with

    arl plugins --test my-dist                  # a distribution name, or one plugin's name
    pytest --pyargs arl.testing --arl-select=my-dist
    pytest --pyargs arl.testing                 # every installed plugin, arl's own too

and add ``-m slow`` (or ``-m "slow or not slow"``) for the long ones (every objective
through arl-train, and with every encoder). Plugin configs are composed the way Hydra
composes them for the stages (``arl.conf`` entry points included), so a package's own
configs are what is tested. docs/plugins.md says what each group's tests require.
"""
