//! Writing an [`Analysis`](super::Analysis): the readable report ([`text`]), JSON ([`json`])
//! and the notation both use for products of factors and multiples of π ([`notation`]).

pub(super) mod json;
pub(super) mod notation;
pub(super) mod text;
