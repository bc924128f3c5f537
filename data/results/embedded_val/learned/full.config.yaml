# Resolved configuration of full.jsonl (t2nav.evaluation.runs.resolved), re-hashed from rule 1 (t2nav.evaluation.runs.rehash)
config: "full"
perception: "learned"
split: "embedded/val"
seed: 0
config_hash: "0947bd57005c5d48"
config_hash_rule: 2
rehashed_from:
  config_hash: "d7ad650745e9cce1"
  config_hash_rule: 1
agent:
  use_term: true
  use_tslc: true
  final_guess: "on"
  detector:
    name: "learned"
    weights: null
    threads: 1
    backend: "auto"
  encoder:
    name: "efficientnet-lite0"
    backend: "auto"
  perception_interval_steps: 2
  map:
    cell_m: 0.05
    size_m: 36.0
  matching:
    w_feature: 0.7
    cos_lo: 0.5
    cos_hi: 0.9
    w_colour: 0.7
    colour_lo: 0.85
    colour_hi: 0.95
    context_radius_m: 2.5
    full_score: 0.55
    reid: "dense"
    w_reid: 0.35
    reid_lo: 6.0
    reid_hi: 20.0
  navigator:
    inflate_m: 0.15
    plan_factor: 2
    init_spin: true
    replan_interval_steps: 4
    frontier_interval_steps: 10
    frontier_min_cells: 8
    approach_score: 0.2
    verify_score: 0.525
    verify_max_turns: 3
    switch_margin: 0.15
    stop_distance_m: 0.8
    approach_budget_steps: 150
    final_guess_frac: 0.6
    loop_response: "blacklist"
    blacklist_radius_m: 2.0
    blacklist_steps: 60
  term:
    K: 100
    gamma: 0.95
    alpha: 0.5
    sigma_p_m: 0.5
    lam: 1.3862943611198906
    tau: 0.6
    normalize_features: true
    assignment: "similarity"
  tslc:
    r: 0.5
    eps_max_m: 5.0
    tau_p: 0.1
    theta_w: 2.0
    interval_steps: 10
    min_poses: 10
    w2_weight: 0.7
    landscape_weight: 0.3
    r_search_m: 3.0
    landscape_layers: 3
    landscape_t_min_m: 0.0
    landscape_resolution: 100
    mode: "cumulative"
    window_poses: 30
    min_features: 3
    exclude_recent_signatures: 0
    reduction: "epsnet"
    epsnet_radius_m: 0.3
    epsnet_cap: 150
    epsnet_growth: 1.25
    prune_with_bounds: true
  recognition: "detector"
  loops: "tslc"
  recognition_iou: 0.5
world:
  width_px: 160
  height_px: 120
  hfov_deg: 79.0
  camera_height_m: 0.88
  forward_step_m: 0.25
  turn_angle_deg: 30.0
  agent_radius_m: 0.1
  agent_height_m: 0.88
  depth_min_m: 0.0
  depth_max_m: 10.0
  max_steps: 500
  success_distance_m: 1.0
  allow_sliding: true
  geodesic_cell_m: 0.05
