//! placeholder replaced by the wgpu backend
use crate::scene::Scene;
use crate::solver::{Backend, ControlHost, HostFields};
pub fn hardware_adapter_present() -> bool { false }
pub fn adapters() -> Vec<String> { vec![] }
pub struct GpuBackend;
impl GpuBackend { pub fn new(_s: &Scene, _a: Option<&str>) -> Result<GpuBackend, String> { Err("todo".into()) } pub fn copy_bandwidth(&self) -> Option<f64> { None } }
impl Backend for GpuBackend {
    fn kind(&self) -> &'static str { "gpu" }
    fn adapter(&self) -> String { String::new() }
    fn advance_to(&mut self, _t: f64, _m: u64) -> ControlHost { unimplemented!() }
    fn control(&mut self) -> ControlHost { unimplemented!() }
    fn sums(&mut self) -> [f64; 5] { unimplemented!() }
    fn fields(&mut self) -> HostFields { unimplemented!() }
}
