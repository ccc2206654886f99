#!/bin/bash
# The runs of docs/results/README.md, "Which part of town02's look holds the car" (from the
# repository root, after stop_heads_chain.sh: it diagnoses that chain's 1 h models and
# fine-tunes the same BC and no-pre-training encoders on the same labels). Each step is skipped
# when its result is there.
export SDL_VIDEODRIVER=offscreen
cd "$(dirname "$0")/../.." && mkdir -p runs/ab runs/look
P=runs/pretrain/cpu_t1_50h_dd7d357e9a
ft() {  # name seed encoder extra...
  local name=$1 seed=$2 enc=$3; shift 3
  [ -f runs/ab/probe_$name/probe.json ] && return
  arl-probe seed=$seed encoder_ckpt=$P/$enc/seed0/encoder.pt mode=finetune data.train=data/cpu_t1_50h_labelled_1h \
    data.test=data/cpu_t2_test_1h steps=2000 batch_size=120 trainer=cpu data.num_workers=1 progress=false \
    out_dir=runs/ab/probe_$name balance=standing_near "$@" > runs/ab/probe_$name.log 2>&1
}
. docs/results/chain_steps.sh
look() {  # name models [--look DONOR:PARTS]: 12 routes of town02, cut at 1,200 steps
  local name=$1 models=$2; shift 2
  [ -f runs/look/$name.json ] && return
  python tools/drive_diagnosis.py --models $models --conditions town02/train --routes 12 --max-route-m 300 \
    --max-steps 1200 --out runs/look/$name "$@" > runs/look/$name.log 2>&1
}
full() {  # name models look: the benchmark's 25 routes, uncut, for the success rate
  [ -f runs/look/$1.json ] && return
  python tools/drive_diagnosis.py --models $2 --conditions town02/train --routes 25 --max-route-m 300 \
    --out runs/look/$1 --look $3 > runs/look/$1.log 2>&1
}
M=runs/ab/probe_h1_near
for part in all road grass lane_marking sidewalk buildings; do look near_$part $M --look town01:$part; done
full near_road_25 $M town01:road; full near_all_25 $M town01:all
ft h1_near_gamma 0 bc augment.name=photometric augment.gamma=0.5 & ft h1_near_gamma1 0 bc augment.name=photometric augment.gamma=1.0 & wait
drv h1_near_gamma town02 train empty & drv h1_near_gamma town01 train empty & wait
drv h1_near_gamma1 town02 train empty & drv h1_near_gamma1 town01 train empty & wait
drv h1_near_gamma town02 train regular
A="runs/ab/probe_h1_near_photo runs/ab/probe_h1_near_gamma"
look augment_none "$A"; look augment_road "$A" --look town01:road
# a second fine-tuning seed of the default and of photometric + gamma 0.5
ft h1_near_s1 1 bc & ft h1_near_gamma_s1 1 bc augment.name=photometric augment.gamma=0.5 & wait
drv h1_near_gamma_s1 town02 train empty & drv h1_near_s1 town02 train empty & wait
drv h1_near_gamma_s1 town01 train empty & drv h1_near_s1 town01 train empty & wait
# no pre-training, fine-tuned as the cpu scale now does, without the tone curve, and between
ft h1_none_gamma 0 none augment.name=photometric augment.gamma=0.5
drv h1_none_gamma town01 train empty; drv h1_none_gamma town02 train empty
ft h1_none_s1 1 none & ft h1_none_gamma_s1 1 none augment.name=photometric augment.gamma=0.5 & wait
drv h1_none_s1 town01 train empty & drv h1_none_gamma_s1 town01 train empty & wait
ft h1_none_gamma25 0 none augment.name=photometric augment.gamma=0.25 & ft h1_none_photo 0 none augment.name=photometric & wait
drv h1_none_gamma25 town01 train empty & drv h1_none_photo town01 train empty & wait
G="augment.name=photometric augment.gamma=0.25"
ft h1_none_gamma25_s1 1 none $G & ft h1_near_gamma25 0 bc $G & wait
drv h1_none_gamma25_s1 town01 train empty & drv h1_near_gamma25 town02 train empty & wait
drv h1_near_gamma25 town01 train empty
# the photometric jitter without the tone curve, a second fine-tuning seed of BC and of no pre-training
ft h1_near_photo_s1 1 bc augment.name=photometric & ft h1_none_photo_s1 1 none augment.name=photometric & wait
drv h1_near_photo_s1 town02 train empty & drv h1_none_photo_s1 town01 train empty & wait
drv h1_near_photo_s1 town01 train empty
