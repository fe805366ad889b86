//! relkin
