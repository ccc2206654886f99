"""The ``arl-report`` console script."""

from arl.cli.app import stage_main

main = stage_main("report", "arl.report.run:run")

if __name__ == "__main__":
    main()
