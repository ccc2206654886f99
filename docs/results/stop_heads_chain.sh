#!/bin/bash
# The runs of docs/results/README.md, "What the stop heads see, and the labelled set's size"
# (run from the repository root after lights_chain.sh, on its 2.5 m data and encoders).
export SDL_VIDEODRIVER=offscreen
cd "$(dirname "$0")/../.." && mkdir -p runs/ab
arl data subset data/cpu_t1_50h --hours 1.0 --out data/cpu_t1_50h_labelled_1h --seed 0
P=runs/pretrain/cpu_t1_50h_dd7d357e9a
ft() {  # name encoder labels extra...
  local name=$1 enc=$2 labels=$3; shift 3
  [ -f runs/ab/probe_$name/probe.json ] && return
  arl-probe seed=0 encoder_ckpt=$P/$enc/seed0/encoder.pt mode=finetune \
    data.train=data/cpu_t1_50h_labelled_$labels data.test=data/cpu_t2_test_1h steps=2000 batch_size=120 \
    trainer=cpu data.num_workers=1 progress=false out_dir=runs/ab/probe_$name "$@" > runs/ab/probe_$name.log 2>&1
}
. docs/results/chain_steps.sh
both() { drv $1 town01 train empty & drv $1 town02 train empty & wait; }
ft nospeed_near bc 0.2h inputs=no_speed balance=standing_near & ft nospeed_label bc 0.2h inputs=no_speed balance=label & wait
both nospeed_near; both nospeed_label
ft coi_near bc 0.2h inputs=classes_on_image balance=standing_near & ft coi_label bc 0.2h inputs=classes_on_image balance=label & wait
both coi_near; both coi_label
ft h1_coi_near bc 1h inputs=classes_on_image balance=standing_near & ft h1_near bc 1h balance=standing_near & wait
both h1_coi_near; both h1_near
ft h1_near_none none 1h balance=standing_near & ft h1_near_photo bc 1h balance=standing_near augment.name=photometric & wait
both h1_near_none; both h1_near_photo
drv h1_near town01 train regular & drv h1_near town02 train regular & wait
diag() { python tools/drive_diagnosis.py --models runs/ab/probe_$1 --conditions $2 --routes 12 --max-route-m 300 \
  --max-steps 1200 --out runs/ab/diag_$1; }
diag near "town02/train town01/train"; diag nospeed_near "town02/train town01/train"
diag coi_near "town02/train town01/train"; diag h1_coi_near "town02/train town01/train"; diag h1_near town02/train
