# The step the chain scripts of docs/results share (sourced, not run): drive a fine-tuned
# model's 25 routes, skipped when its results are there.
drv() {  # name town weather traffic: runs/ab/probe_NAME driven into runs/ab/drive_NAME/TOWN_WEATHER_TRAFFIC
  local out=runs/ab/drive_$1/$2_$3_$4
  mkdir -p runs/ab/drive_$1
  [ -f $out/results.json ] && return
  arl-drive agent=affordances affordances=model model_ckpt=runs/ab/probe_$1 town=$2 weather=$3 traffic=$4 \
    routes=25 max_route_m=300 repetitions=1 weathers_per_route=one workers=1 out_dir=$out > $out.log 2>&1
}
