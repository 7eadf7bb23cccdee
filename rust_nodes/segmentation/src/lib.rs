//! Road segmentation: the paper's U-Net run by ONNX Runtime (unet), and the classical baseline
//! the paper says fails on snow, Otsu's threshold on the grey image (otsu); metrics for both.
pub mod metrics;
pub mod otsu;
pub mod unet;
