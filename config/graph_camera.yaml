# Floor camera graph (docs/vision.md): camera_source -> /camera/image_raw -> contour_extractor ->
# /left/contact/{contour,dots,markers}. Runs beside the default graph:
#   shoe-floor graph --config config/graph_camera.yaml
# Images are 1 MiB at 112 Hz: both nodes load config/fastdds_shm.xml (16 MiB shared-memory
# segments) through FASTRTPS_DEFAULT_PROFILES_FILE unless it is already set.
# camera_source.source: device index ("0"), video file, image folder or "synthetic[:N]".
/shoe_floor_graph:
  ros__parameters:
    nodes: ["camera_source:/camera_source", "contour_extractor:/left/contour_extractor"]
    devices: []
    # the camera pipeline yields to the alert chain when the cores are short (bench latency
    # --camera-nice, docs/benchmarks.md: alert path p50 7-13 ms at nice 10 vs 19-87 ms at 0 on
    # 2 cores, camera frames missed the same)
    background_nodes: ["/camera_source", "/left/contour_extractor"]
    background_nice: 10

# the camera model, written once for both nodes ("/**": every node of this graph)
/**:
  ros__parameters:
    camera:
      width_px: 1024
      height_px: 1024
      fx_px: 2000.0
      fy_px: 2000.0
      cx_px: 511.5
      cy_px: 511.5
      distortion: [0.0025, 0.0, 0.0, 0.0, 0.0]
      scale_m_per_px: 0.0003

/camera_source:
  ros__parameters:
    source: "synthetic"
    rate_hz: 112.0
    loop: true
    max_frames: 0
    wait_subscribers: 0
    exposure_latency_s: 0.0
    frame_id: "camera_optical"

/left/contour_extractor:
  ros__parameters:
    foot: "left"
    frame_rate_hz: 112.0
    frame_decimation: 1         # process 1 frame in N (explicit; /diagnostics decimated_frames)
    image_queue_depth: 5        # image frames queued for the extractor: the newest, not a backlog (a recorder keeps 30)
    max_frame_lag_s: 0.05       # a frame that waited longer than this in its queue (take time - DDS receive time) is skipped (stale_frames_skipped): a busy extractor catches up instead of working through its queue (0 = never)
    opencv_threads: 1           # cv2.setNumThreads of the process (0 = leave the process's setting as it is)
    markers_rate_hz: 15.0
    use_camera_info: true
    vision:
      use_roi: true
      roi_margin_px: 60
      blank_std_threshold: 3.0
      contour:
        laser_threshold: 200
        downsample: 2
        close_kernel_px: 3
        min_area_px: 1500.0
        max_laser_fraction: 0.15
        approx_epsilon_px: 0.5
        hull_fallback: true
      dots:
        dot_threshold: 0
        dot_threshold_fraction: 0.5
        laser_level: 200
        mask_blur_px: 3
        subpixel: "weighted"
        min_area_fraction: 0.35
        max_area_fraction: 2.0
        landmark_gate_m: 0.004
        pair_tolerance_m: 0.0015
        max_hypothesis_pairs: 30
        min_landmarks: 3
        dot_gate_fraction: 0.4
        slip_speed_threshold_m_s: 0.005
        max_frame_gap_s: 0.05
    layout:
      length_m: 0.27
      heel_half_width_m: 0.034
      forefoot_half_width_m: 0.05
      dot_diameter_m: 0.003
      dot_pitch_m: 0.008
      edge_margin_m: 0.004
      landmark_diameter_m: 0.006
      n_landmarks: 25
      landmark_min_separation_m: 0.02
      landmark_clearance_m: 0.003
      seed: 7
