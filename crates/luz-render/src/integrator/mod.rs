//! Integrators: what colour a camera ray brings back. Today the classic
//! recursive tracer; path tracing, radiosity and photon mapping come later,
//! each as a file of its own behind the same driver.

pub mod whitted;
