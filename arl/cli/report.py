"""The ``arl-report`` console script."""

from arl.cli.app import stage_main

main = stage_main("report", "arl.report.run:run", "arl.schema.report:Report")

if __name__ == "__main__":
    main()
