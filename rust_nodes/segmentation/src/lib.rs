//! Road segmentation. For now the classical baseline the paper says fails on snow: Otsu's
//! threshold on the grey image. The U-Net (ONNX Runtime) joins it here.
pub mod metrics;
pub mod otsu;
