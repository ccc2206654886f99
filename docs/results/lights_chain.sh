#!/bin/bash
# The runs of docs/results/README.md, "Where the red-light label comes on" (run from the repository root,
# once per data set: each collection replaced data/ and runs/pretrain/cpu_t1_50h_dd7d357e9a).
export SDL_VIDEODRIVER=offscreen
cd "$(dirname "$0")/../.." && mkdir -p runs/ab
for d in cpu_t1_test_1h cpu_t2_test_1h cpu_t1_50h; do
  [ -f data/$d/manifest.json ] || arl-collect dataset=$d out_dir=data/$d workers=2 progress=false > runs/ab/collect_$d.log 2>&1
done
arl data subset data/cpu_t1_50h --hours 0.2 --out data/cpu_t1_50h_labelled_0.2h --seed 0
arl-train -m objective=bc,none seed=0 encoder=tiny_grid trainer=cpu trainer.max_steps=3000 data.batch_size=64 \
  data.train=data/cpu_t1_50h data.num_workers=1 "data.cameras=[central,left,right]" "++objective.lr_milestones=[2250]" \
  out_dir=runs/pretrain/cpu_t1_50h_dd7d357e9a "hydra.sweep.subdir=\${objective.name}/seed\${seed}"
P=runs/pretrain/cpu_t1_50h_dd7d357e9a
ft() {  # name encoder extra...
  local name=$1 enc=$2; shift 2
  [ -f runs/ab/probe_$name/probe.json ] && return
  arl-probe seed=0 encoder_ckpt=$P/$enc/seed0/encoder.pt mode=finetune inputs=joint \
    data.train=data/cpu_t1_50h_labelled_0.2h data.test=data/cpu_t2_test_1h steps=2000 batch_size=120 \
    trainer=cpu data.num_workers=1 progress=false out_dir=runs/ab/probe_$name "$@" > runs/ab/probe_$name.log 2>&1
}
. docs/results/chain_steps.sh
ft near bc balance=standing_near & ft balance bc balance=standing & wait
drv near town01 train empty & drv balance town01 train empty & wait
drv near town02 train empty & drv balance town02 train empty & wait
ft near_none none balance=standing_near & drv near town01 train regular & wait
drv near_none town01 train empty & drv near town02 train regular & wait
echo CHAIN_D_DONE
