"""The ``arl-drive`` console script."""

from arl.cli.app import stage_main

main = stage_main("drive", "arl.drive.run:run", "arl.schema.drive:Drive")

if __name__ == "__main__":
    main()
