//! Watching the ROS master: is it there, and does it still know our node?
//!
//! A master that stops answering is a lost connection; a master that answers but no longer
//! lists our registrations was restarted, and the node must register again (ROS1 masters
//! keep no state across restarts, and peers only find each other through them).

use std::time::Duration;

use roslibrust::ros1::{MasterClient, SystemState};

/// What the master said about our node.
pub(crate) enum MasterView {
    /// The master lists our registration.
    Registered,
    /// The master answers but does not know our registration (it was restarted).
    NotRegistered,
    /// No answer (the string says why).
    Unreachable(String),
}

/// A reusable client for the master's XML-RPC API (building one is costly: it sets up TLS).
pub(crate) struct MasterWatch {
    uri: String,
    caller_id: String,
    client: Option<MasterClient>,
}

/// `name` as the master lists it (roslibrust registers every node name as global).
pub(crate) fn global_name(name: &str) -> String {
    if name.starts_with('/') {
        name.to_string()
    } else {
        format!("/{name}")
    }
}

impl MasterWatch {
    pub(crate) fn new(uri: &str, node_name: &str) -> Self {
        Self {
            uri: uri.to_string(),
            caller_id: global_name(node_name),
            client: None,
        }
    }

    /// Asks the master for its system state (at most `timeout`) and whether `ours` finds
    /// our registration in it.
    pub(crate) async fn check(
        &mut self,
        timeout: Duration,
        ours: impl Fn(&SystemState, &str) -> bool,
    ) -> MasterView {
        if self.client.is_none() {
            // The client URI is only used for registrations, which this client never makes.
            let make = MasterClient::new(&self.uri, "http://127.0.0.1:0", &self.caller_id);
            match tokio::time::timeout(timeout, make).await {
                Ok(Ok(c)) => self.client = Some(c),
                Ok(Err(e)) => return MasterView::Unreachable(format!("{e}")),
                Err(_) => {
                    return MasterView::Unreachable(format!(
                        "no answer within {:.3} s",
                        timeout.as_secs_f64()
                    ));
                }
            }
        }
        let Some(client) = &self.client else {
            return MasterView::Unreachable("no client".into());
        };
        match tokio::time::timeout(timeout, client.get_system_state()).await {
            Ok(Ok(state)) if ours(&state, &self.caller_id) => MasterView::Registered,
            Ok(Ok(_)) => MasterView::NotRegistered,
            Ok(Err(e)) => MasterView::Unreachable(format!("{e}")),
            Err(_) => {
                MasterView::Unreachable(format!("no answer within {:.3} s", timeout.as_secs_f64()))
            }
        }
    }
}
