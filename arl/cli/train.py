"""The ``arl-train`` console script."""

from arl.cli.app import stage_main

main = stage_main("train", "arl.train.run:run", "arl.schema.train:Train")

if __name__ == "__main__":
    main()
