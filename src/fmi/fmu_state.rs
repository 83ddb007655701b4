//! The FMU state calls of both APIs over the same [`Snapshot`] blobs: an FMU state an importer
//! holds is a boxed Snapshot, whichever API made it.
//!
//! Safety, for every function here: each pointer is null or what the standard says it is, an
//! FMU state this FMU made or a buffer of the given size, as the exports receive them.
#![allow(clippy::missing_safety_doc)]

use super::guard::{slice, slice_mut, Outcome};
use super::instance::Instance;
use super::snapshot::Snapshot;
use super::types::Status;
use libc::{c_void, size_t};
use std::ptr;

/// Stores `snapshot` in `*state`: a new box, or over the importer's state of ours.
unsafe fn put(state: *mut *mut c_void, snapshot: Snapshot) {
    if (*state).is_null() {
        *state = Box::into_raw(Box::new(snapshot)) as *mut c_void;
    } else {
        *((*state) as *mut Snapshot) = snapshot;
    }
}

pub unsafe fn get(inst: &mut Instance, state: *mut *mut c_void) -> Outcome {
    if state.is_null() {
        return Err("FMUstate is a null pointer".into());
    }
    put(state, Snapshot::of(&inst.core));
    Ok(Status::Ok)
}

pub unsafe fn set(inst: &mut Instance, state: *mut c_void) -> Outcome {
    if state.is_null() {
        return Err("FMUstate is a null pointer".into());
    }
    inst.core = (*(state as *const Snapshot)).restore(&inst.core)?;
    Ok(Status::Ok)
}

pub unsafe fn free(state: *mut *mut c_void) -> Outcome {
    if state.is_null() {
        return Err("FMUstate is a null pointer".into());
    }
    if !(*state).is_null() {
        drop(Box::from_raw((*state) as *mut Snapshot));
        *state = ptr::null_mut();
    }
    Ok(Status::Ok)
}

pub unsafe fn size(state: *mut c_void, size: *mut size_t) -> Outcome {
    if state.is_null() || size.is_null() {
        return Err("FMUstate or size is a null pointer".into());
    }
    *size = (*(state as *const Snapshot)).serialize()?.len();
    Ok(Status::Ok)
}

pub unsafe fn serialize(state: *mut c_void, bytes: *mut u8, size: size_t) -> Outcome {
    if state.is_null() {
        return Err("FMUstate is a null pointer".into());
    }
    let blob = (*(state as *const Snapshot)).serialize()?;
    if size != blob.len() {
        return Err(format!(
            "buffer of {size} bytes for a state of {} bytes",
            blob.len()
        ));
    }
    let out = slice_mut(bytes, size, "serializedState")?;
    out.copy_from_slice(&blob);
    Ok(Status::Ok)
}

pub unsafe fn deserialize(bytes: *const u8, size: size_t, state: *mut *mut c_void) -> Outcome {
    if state.is_null() {
        return Err("FMUstate is a null pointer".into());
    }
    let snapshot = Snapshot::deserialize(slice(bytes, size, "serializedState")?)?;
    put(state, snapshot);
    Ok(Status::Ok)
}
