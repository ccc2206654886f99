"""The ``arl-experiment`` console script."""

from arl.cli.app import stage_main

main = stage_main("reproduce", "arl.experiment.run:run")

if __name__ == "__main__":
    main()
