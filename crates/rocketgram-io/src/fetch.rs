//! The download from the ThrustCurve.org API. (Owned by the download work; stub.)
