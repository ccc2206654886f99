"""The ``arl-probe`` console script."""

from arl.cli.app import stage_main

main = stage_main("probe", "arl.probe.run:run", "arl.schema.probe:Probe")

if __name__ == "__main__":
    main()
