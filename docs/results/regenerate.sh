#!/usr/bin/env bash
# Re-make the committed cpu tables of docs/results from their committed runs, with the
# committed code (OUT=folder to write elsewhere, say to diff): bash docs/results/regenerate.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${OUT:-docs/results}
R=docs/results/runs
list() { local base=$1; shift; local out=""; for x in "$@"; do out+="$base/$x,$base/${x}_image_only,"; done; echo "${out%,}"; }
rep() { nice -n 10 arl-report progress=false out_dir=$OUT "$@" > /dev/null 2>>"${TMPDIR:-/tmp}/arl-regenerate.err"; }
mkdir -p $OUT
rep "runs=[$(list $R/table1_linear_probe_cpu/probe none stdim forward inverse bc aco ego_motion)]" "title='Table 1: linear probes (1% labels), test in town02'" name=table1_linear_probe_cpu
rep "runs=[$(list $R/table2_random_vs_expert_cpu/probe none stdim stdim_random forward forward_random inverse inverse_random)]" "title='Table 2: expert against random pre-training data (20 h), linear probes, test in town02'" name=table2_random_vs_expert_cpu
rep "runs=[$(list $R/supp_town01_probe_cpu/probe none stdim forward inverse bc aco ego_motion)]" "title='Supplementary: linear probes (1% labels), test in town01'" name=supp_town01_probe_cpu
rep "runs=[$R/table3_driving_cpu/drive/none,$R/table3_driving_cpu/drive/stdim,$R/table3_driving_cpu/drive/forward,$R/table3_driving_cpu/drive/inverse,$R/table3_driving_cpu/drive/bc,$R/table3_driving_cpu/drive/aco,$R/table3_driving_cpu/drive/ego_motion]" "title='Table 3: driving success (%) after fine-tuning with 10% labels'" name=table3_driving_cpu
rep 'runs=[docs/results/runs/table4_data_ablation_cpu/drive/half_hour_labels_no_data,docs/results/runs/table4_data_ablation_cpu/drive/half_hour_labels_5_h_data,docs/results/runs/table4_data_ablation_cpu/drive/half_hour_labels_20_h_data,docs/results/runs/table4_data_ablation_cpu/drive/half_hour_labels_50_h_data,docs/results/runs/table3_driving_cpu/drive/none,docs/results/runs/table4_data_ablation_cpu/drive/five_hours_labels_5_h_data,docs/results/runs/table4_data_ablation_cpu/drive/five_hours_labels_20_h_data,docs/results/runs/table3_driving_cpu/drive/bc]' 'labels=["","","","",five hours labels\, no data,"","",five hours labels\, 50 h data]' "title='Table 4: pre-training data (BC) against labelled data, driving success (%)'" name=table4_data_ablation_cpu
rep 'runs=[docs/results/runs/table3_driving_cpu/drive/bc,docs/results/runs/supp_bc_driving_vs_pretraining_cpu/drive/bc_end_to_end]' name=supp_bc_driving_vs_pretraining_cpu "title='Supplementary: BC driving against BC pre-training, driving success (%)'"
rep 'runs=[docs/results/runs/table4_data_ablation_cpu/drive/half_hour_labels_no_data/town01_train,docs/results/runs/table4_data_ablation_cpu/drive/half_hour_labels_50_h_data/town01_train,docs/results/runs/supp_speed_control_cpu/drive/no_data_no_speed,docs/results/runs/supp_speed_control_cpu/drive/50_h_data_no_speed]' "title='Supplementary: half hour labels with the speed hidden from the heads, driving success (%)'" name=supp_speed_control_cpu
rep 'runs=[docs/results/runs/human_expert_cpu/drive_none,docs/results/runs/human_expert_cpu/drive_paper,docs/results/runs/human_expert_cpu/drive_speed]' 'labels=[no pre-training fine-tuned as the paper,BC fine-tuned as the paper,BC with speed_loss 0.2 and speed_dropout 0.5]' "title='The human-like expert data, 0.2 h labels, one pre-training seed: no pre-training and BC fine-tuned as the paper, BC with the speed measures'" name=human_expert_cpu
rep "runs=[$R/human_expert_cpu/drive_paper,$R/human_expert_cpu/drive_balance,$R/human_expert_cpu/drive_balance_drop,$R/human_expert_cpu/drive_paper_1h,$R/human_expert_cpu/drive_speed,$R/human_expert_cpu/drive_none,$R/human_expert_cpu/drive_balance_none]" 'labels=["BC, paper weighting","BC, balance=standing","BC, balance=standing and speed_dropout 0.5","BC, paper weighting, 1 h labels","BC, speed_loss 0.2 and speed_dropout 0.5","no pre-training, paper weighting","no pre-training, balance=standing"]' "title='Fine-tuning against the speed shortcut on the human-like expert data: one pre-training seed, 0.2 h labels unless named'" name=finetune_measures_cpu
nice -n 10 arl findings --experiments $R --scale cpu --ground-truth $R/ground_truth_town01 \
  --row "supp_bc_driving_vs_pretraining:bc=$R/table3_driving_cpu/drive/bc" \
  --row "table4_data_ablation:five hours labels, no data=$R/table3_driving_cpu/drive/none" \
  --row "table4_data_ablation:five hours labels, 50 h data=$R/table3_driving_cpu/drive/bc" \
  --out $OUT/findings.md > /dev/null
