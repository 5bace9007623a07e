//! Every frame decoder of `gmlmpc_canopen` on arbitrary frames, and the power-state code on
//! arbitrary statuswords: none may panic, and whatever `Message::decode` accepts must decode
//! again to the same message after re-encoding.
//!
//! Input layout: byte 0 flags (bit 0 extended id, bit 1 remote), bytes 1–4 the identifier
//! (little-endian, masked to 11 or 29 bits), byte 5 the node id the node-specific decoders
//! expect, byte 6 the length (mod 9), then the data; the whole tail is also read as statuswords.
#![no_main]

use embedded_can::{ExtendedId, Frame, Id, StandardId};
use gmlmpc_canopen::cia402::{
    BringUp, BringUpLimits, Command, Statusword, Target, next_controlword,
};
use gmlmpc_canopen::emcy::Emergency;
use gmlmpc_canopen::nmt::{Heartbeat, Nmt};
use gmlmpc_canopen::pdo::{
    CstSetpoint, CsvSetpoint, PdoMessage, StatusPosition, VelocityTorque,
};
use gmlmpc_canopen::sdo::{SdoRequest, SdoResponse};
use gmlmpc_canopen::sync::Sync;
use gmlmpc_canopen::{CanFrame, CobId, Message, NodeId};
use libfuzzer_sys::fuzz_target;

fn frame(input: &[u8]) -> Option<(CanFrame, NodeId)> {
    let (head, tail) = input.split_at_checked(7)?;
    let raw = u32::from_le_bytes([head[1], head[2], head[3], head[4]]);
    let id: Id = if head[0] & 1 != 0 {
        ExtendedId::new(raw & 0x1FFF_FFFF)?.into()
    } else {
        StandardId::new((raw & 0x7FF) as u16)?.into()
    };
    let node = NodeId::new((head[5] % 127) + 1).ok()?;
    let len = usize::from(head[6] % 9).min(tail.len());
    let f = if head[0] & 2 != 0 {
        CanFrame::new_remote(id, len)?
    } else {
        CanFrame::new(id, &tail[..len])?
    };
    Some((f, node))
}

fn reencode(m: Message) -> Option<CanFrame> {
    Some(match m {
        Message::Nmt(x) => x.encode(),
        Message::Sync(x) => x.encode(),
        Message::Emergency(x) => x.encode(),
        Message::Heartbeat(x) => x.encode(),
        Message::SdoRequest(n, x) => x.encode(n),
        Message::SdoResponse(n, x) => x.encode(n),
        Message::CstSetpoint(n, x) => x.encode(n),
        Message::CsvSetpoint(n, x) => x.encode(n),
        Message::StatusPosition(n, x) => x.encode(n),
        Message::VelocityTorque(n, x) => x.encode(n),
        Message::UnmappedPdo(..) => return None,
    })
}

fuzz_target!(|input: &[u8]| {
    if let Some((f, node)) = frame(input) {
        let _ = CobId::of_frame(&f);
        let _ = Nmt::decode(&f);
        let _ = Heartbeat::decode_any(&f);
        let _ = Heartbeat::decode(node, &f);
        let _ = Sync::decode(&f);
        let _ = Emergency::decode_any(&f);
        let _ = Emergency::decode(node, &f);
        let _ = SdoRequest::decode(node, &f);
        let _ = SdoRequest::decode_any(&f);
        let _ = SdoResponse::decode(node, &f);
        let _ = SdoResponse::decode_any(&f);
        let _ = CstSetpoint::decode(node, &f);
        let _ = CsvSetpoint::decode(node, &f);
        let _ = StatusPosition::decode_any(&f);
        let _ = VelocityTorque::decode(node, &f);
        if let Ok(m) = Message::decode(&f)
            && let Some(again) = reencode(m)
        {
            assert_eq!(Message::decode(&again), Ok(m));
        }
    }
    let mut bring_up = BringUp::new(BringUpLimits {
        steps_per_state: 4,
        fault_resets: 2,
    });
    let mut last = 0u16;
    for w in input.chunks_exact(2) {
        let sw = u16::from_le_bytes([w[0], w[1]]);
        if let Ok(state) = Statusword(sw).state() {
            for target in [
                Target::OperationEnabled,
                Target::QuickStop,
                Target::Disabled,
            ] {
                let cw = next_controlword(state, target, last);
                let _ = state.after(Command::decode(last, cw));
                last = cw;
            }
        }
        let _ = bring_up.step(sw);
    }
});
