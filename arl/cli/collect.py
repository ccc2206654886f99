"""The ``arl-collect`` console script."""

from arl.cli.app import stage_main

main = stage_main("collect", "arl.collect.run:run", "arl.schema.collect:Collect")

if __name__ == "__main__":
    main()
