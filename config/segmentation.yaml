# segmentation_node parameters, with their defaults (launch/segmentation.launch loads this file
# into the node's private namespace).
#   model      ONNX model of the road U-Net; empty = models/road_unet.onnx of this checkout
#              (models/README.md: how it was trained, its held-out figures)
#   threads    ONNX Runtime intra-op threads (the speed figures in docs/segmentation.md are for 2)
#   threshold  road probability above which a pixel is road: 0.35 for the shipped model, chosen
#              on the monitoring set (seeds 20000..20011, never the test seeds; models/README.md)
#   overlay    also publish road_mask/overlay (rgb8: road tinted magenta over the camera image)
model: ""
threads: 2
threshold: 0.35
overlay: false
