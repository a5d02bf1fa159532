//! Who may do what on a room router, and what a router never waits for (issue 21 §2).
//!
//! Every room router runs mutual TLS on its `tls/` endpoints and zenoh access control, default
//! deny. The subjects are by link protocol, certificate name **and network interface**:
//! - plain TCP on the loopback interface: the host's own nodes (and whoever has a shell on it);
//! - TLS with a room host's certificate on a **room** interface (one of this PC's non-loopback
//!   listen endpoints that is not an outside one): the rig, which may do anything;
//! - TLS with any other certificate of the room's CA (or a listed engineer's) on an **outside**
//!   interface: an engineer, who may only subscribe to and receive the telemetry.
//!
//! So a room host's certificate used from outside gets an engineer's rights, not the rig's, and
//! an engineer's certificate presented on the room network gets nothing: the edge's outside
//! interface is the only way in.
//!
//! And a router **drops** telemetry for a TLS link (another PC: a room host or an engineer)
//! whose queue is full instead of waiting for it. Reliable telemetry (the FFB status, health) is
//! published with zenoh's blocking congestion control, and a router forwarding it waits up to
//! zenoh's `wait_before_close` (5 s) for queue space on the receiver's link, on its receive
//! thread, routing nothing else meanwhile: an engineer whose client stopped reading held the
//! edge router still for 5.0 s (`tests/router_stopped_reader.rs`), and a stalled room PC would do
//! the same to the cockpit's router, freezing the view on the projectors. Dropping loses only
//! what does not fit; waiting lost everything for 5 s and then closed the link anyway.

use anyhow::{bail, Result};
use std::net::IpAddr;

/// A room router's TLS side: its certificate and key, the room's CA, the certificate names of
/// the room's own hosts, and where and which engineers may connect.
#[derive(Debug, Clone, PartialEq)]
pub struct RouterTls {
    pub ca: std::path::PathBuf,
    pub certificate: std::path::PathBuf,
    pub private_key: std::path::PathBuf,
    /// The room's hosts (the `[[host]]` names of `launch/room.toml`): over TLS on a room
    /// interface with one of these names they are the rig, and may do anything.
    pub room_hosts: Vec<String>,
    /// Engineers let in (empty: any other certificate of the room's CA).
    pub engineers: Vec<String>,
    /// Where engineers may connect.
    pub engineers_on: EngineersOn,
}

/// The interfaces on which a router lets engineers in.
#[derive(Debug, Clone, PartialEq)]
pub enum EngineersOn {
    /// These `tls/` listen endpoints face the outside network: engineers on their interfaces
    /// only, and room hosts only on the other (room) interfaces.
    Outside(Vec<String>),
    /// No engineer at all (a room host that is not the edge).
    Nowhere,
    /// Any interface, with no interface told apart (a stand-alone `rigsim router` not told its
    /// outside endpoints).
    Anywhere,
}

/// The network interfaces a router's subjects are bound to.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RouterInterfaces {
    /// Interfaces of the non-loopback listen endpoints that are not outside ones.
    pub room: Vec<String>,
    /// Interfaces of the outside endpoints ([`EngineersOn::Outside`]).
    pub outside: Vec<String>,
}

/// The IP address of an endpoint `proto/addr:port`, if it is a literal address.
fn endpoint_ip(e: &str) -> Option<IpAddr> {
    crate::config::endpoint_host_port(e).0.parse().ok()
}

/// This PC's network interfaces holding `ip` (zenoh names a link's interfaces the same way:
/// the interfaces that carry the link's local address).
fn interfaces_with(ip: IpAddr) -> Vec<String> {
    pnet_datalink::interfaces()
        .into_iter()
        .filter(|i| i.ips.iter().any(|n| n.ip() == ip))
        .map(|i| i.name)
        .collect()
}

/// Resolves the room and outside interfaces of a router listening on `listen`, with
/// `interfaces_of` telling the interfaces holding an address (this PC's: [`interfaces_with`]).
/// Errors name the endpoint and what was expected.
pub fn router_interfaces(
    listen: &[String],
    engineers_on: &EngineersOn,
    interfaces_of: impl Fn(IpAddr) -> Vec<String>,
) -> Result<RouterInterfaces> {
    let outside: &[String] = match engineers_on {
        EngineersOn::Outside(o) => o,
        _ => &[],
    };
    let of = |e: &str, what: &str| -> Result<Vec<String>> {
        let Some(ip) = endpoint_ip(e) else {
            bail!("{what} endpoint {e:?}: expected a literal IP address, e.g. tls/10.78.0.1:7447")
        };
        let names = interfaces_of(ip);
        if names.is_empty() {
            bail!(
                "{what} endpoint {e:?}: no network interface of this PC has the address {ip} \
                 (`ip -br addr` lists them)"
            );
        }
        Ok(names)
    };
    let mut r = RouterInterfaces::default();
    for e in outside {
        if !listen.contains(e) {
            bail!(
                "outside endpoint {e:?}: not one of the router's listen endpoints ({})",
                listen.join(", ")
            );
        }
        if !e.starts_with("tls/") {
            bail!(
                "outside endpoint {e:?}: engineers connect over TLS only; expected tls/ADDR:PORT"
            );
        }
        for i in of(e, "outside")? {
            if !r.outside.contains(&i) {
                r.outside.push(i);
            }
        }
    }
    for e in listen {
        if outside.contains(e) || crate::config::is_loopback_endpoint(e) {
            continue;
        }
        for i in of(e, "room")? {
            if r.outside.contains(&i) {
                bail!(
                    "room endpoint {e:?} is on interface {i}, which also carries an outside \
                     endpoint ({}): the room and the outside must be on different interfaces \
                     for the router to tell room hosts from engineers",
                    outside.join(", ")
                );
            }
            if !r.room.contains(&i) {
                r.room.push(i);
            }
        }
    }
    Ok(r)
}

/// [`router_interfaces`] with this PC's interfaces.
pub fn this_pcs_router_interfaces(
    listen: &[String],
    engineers_on: &EngineersOn,
) -> Result<RouterInterfaces> {
    router_interfaces(listen, engineers_on, interfaces_with)
}

/// The telemetry key expressions of every rig (`rigsim/*/vehicle/**`, ...).
fn telemetry_keys() -> Vec<String> {
    rigsim_schemas::topics::TELEMETRY
        .iter()
        .map(|k| format!("{}/*/{k}", rigsim_schemas::topics::ROOT))
        .collect()
}

/// A room router's access-control rules (zenoh's `access_control` section): default deny, the
/// subjects of the module's doc. Everything else — plain TCP or UDP from another machine
/// included — is refused: inside the room, control, steering torque, inputs and setups are
/// accepted only from the rig's own hosts.
pub fn access_control(t: &RouterTls, ifs: &RouterInterfaces) -> serde_json::Value {
    let telemetry = telemetry_keys();
    let mut subjects = vec![
        // plain TCP on loopback only: a TLS client on loopback is judged by its certificate
        serde_json::json!({ "id": "own-nodes", "interfaces": ["lo"], "link_protocols": ["tcp"] }),
    ];
    let mut trusted = vec!["own-nodes"];
    if !t.room_hosts.is_empty() {
        let mut hosts = serde_json::json!({
            "id": "room-hosts",
            "link_protocols": ["tls"],
            "cert_common_names": t.room_hosts,
        });
        // bound to the room's interfaces wherever they are known, except for a router not told
        // its outside endpoints (there the room and the outside cannot be told apart)
        if !ifs.room.is_empty() && t.engineers_on != EngineersOn::Anywhere {
            hosts["interfaces"] = serde_json::json!(ifs.room);
        }
        subjects.push(hosts);
        trusted.push("room-hosts");
    }
    let mut policies = vec![serde_json::json!({ "rules": ["room-all"], "subjects": trusted })];
    if t.engineers_on != EngineersOn::Nowhere {
        let mut engineer = serde_json::json!({ "id": "engineers", "link_protocols": ["tls"] });
        if !t.engineers.is_empty() {
            engineer["cert_common_names"] = serde_json::json!(t.engineers);
        }
        if !ifs.outside.is_empty() {
            engineer["interfaces"] = serde_json::json!(ifs.outside);
        }
        subjects.push(engineer);
        policies.push(serde_json::json!({
            "rules": ["engineers-ask", "engineers-receive"],
            "subjects": ["engineers"],
        }));
    }
    serde_json::json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": [
            {
                "id": "room-all",
                "messages": ["put", "delete", "declare_subscriber", "query", "reply",
                             "declare_queryable", "liveliness_token", "liveliness_query",
                             "declare_liveliness_subscriber"],
                "flows": ["ingress", "egress"],
                "permission": "allow",
                "key_exprs": ["**"],
            },
            {
                "id": "engineers-ask",
                "messages": ["declare_subscriber", "liveliness_query",
                             "declare_liveliness_subscriber"],
                "flows": ["ingress"],
                "permission": "allow",
                "key_exprs": telemetry,
            },
            {
                "id": "engineers-receive",
                "messages": ["put", "delete", "reply", "liveliness_token"],
                "flows": ["egress"],
                "permission": "allow",
                "key_exprs": telemetry,
            },
        ],
        "subjects": subjects,
        "policies": policies,
    })
}

/// zenoh's `qos/network` overwrite that keeps a router from waiting for another PC: the
/// telemetry it sends out over TLS (to room hosts and engineers alike) is dropped when the
/// link's queue is full, as the 1 kHz topics already are. Control, steering torque, inputs and
/// setups keep their blocking delivery (a lost "stop" is not acceptable); they never go to an
/// engineer (access control), and between the rig's hosts they are rare and small. Plain TCP on
/// loopback (the PC's own nodes) keeps zenoh's delivery as published.
pub fn telemetry_never_blocks() -> serde_json::Value {
    serde_json::json!([{
        "id": "telemetry-to-other-pcs-never-blocks",
        "link_protocols": ["tls"],
        "messages": ["put", "delete"],
        "flows": ["egress"],
        "key_exprs": telemetry_keys(),
        "overwrite": { "congestion_control": "drop" },
    }])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A PC with the edge's interfaces of `launch/room.toml`: eth0 on the room network,
    /// eth1 on the outside one.
    fn edge_pc(ip: IpAddr) -> Vec<String> {
        match ip.to_string().as_str() {
            "10.77.0.9" => vec!["eth0".into()],
            "10.78.0.1" => vec!["eth1".into()],
            "127.0.0.1" => vec!["lo".into()],
            _ => vec![],
        }
    }

    fn listen() -> Vec<String> {
        [
            "tls/10.77.0.9:7447",
            "tls/10.78.0.1:7447",
            "tcp/127.0.0.1:7447",
        ]
        .map(String::from)
        .to_vec()
    }

    fn tls(engineers_on: EngineersOn) -> RouterTls {
        RouterTls {
            ca: "ca.pem".into(),
            certificate: "edge.pem".into(),
            private_key: "edge.key".into(),
            room_hosts: vec!["cockpit".into(), "edge".into()],
            engineers: vec![],
            engineers_on,
        }
    }

    #[test]
    fn the_edge_tells_the_room_from_the_outside_by_interface() {
        let on = EngineersOn::Outside(vec!["tls/10.78.0.1:7447".into()]);
        let ifs = router_interfaces(&listen(), &on, edge_pc).unwrap();
        assert_eq!(ifs.room, ["eth0"]);
        assert_eq!(ifs.outside, ["eth1"]);
        let acl = access_control(&tls(on.clone()), &ifs);
        let subject = |id: &str| {
            acl["subjects"]
                .as_array()
                .unwrap()
                .iter()
                .find(|s| s["id"] == id)
                .cloned()
                .unwrap_or_else(|| panic!("subject {id} in {acl}"))
        };
        assert_eq!(
            subject("room-hosts")["interfaces"],
            serde_json::json!(["eth0"])
        );
        assert_eq!(
            subject("engineers")["interfaces"],
            serde_json::json!(["eth1"])
        );
        assert_eq!(
            subject("own-nodes")["interfaces"],
            serde_json::json!(["lo"])
        );
    }

    #[test]
    fn a_room_host_that_is_not_the_edge_lets_no_engineer_in() {
        let ifs = router_interfaces(&listen(), &EngineersOn::Nowhere, edge_pc).unwrap();
        let acl = access_control(&tls(EngineersOn::Nowhere), &ifs);
        assert!(!acl["subjects"].to_string().contains("engineers"), "{acl}");
        assert!(!acl["policies"].to_string().contains("engineers"), "{acl}");
    }

    #[test]
    fn bad_outside_endpoints_are_named() {
        let cases = [
            (
                "tls/10.78.0.7:7447",
                "not one of the router's listen endpoints",
            ),
            ("tcp/127.0.0.1:7447", "over TLS only"),
        ];
        for (e, why) in cases {
            let on = EngineersOn::Outside(vec![e.into()]);
            let err = router_interfaces(&listen(), &on, edge_pc)
                .unwrap_err()
                .to_string();
            assert!(err.contains(why) && err.contains(e), "{e}: {err}");
        }
        // an address no interface has
        let mut l = listen();
        l.push("tls/10.79.0.1:7447".into());
        let on = EngineersOn::Outside(vec!["tls/10.79.0.1:7447".into()]);
        let err = router_interfaces(&l, &on, edge_pc).unwrap_err().to_string();
        assert!(
            err.contains("no network interface of this PC has the address 10.79.0.1"),
            "{err}"
        );
        // the room and the outside on one interface cannot be told apart
        let one_nic = |ip: IpAddr| match ip.to_string().as_str() {
            "127.0.0.1" => vec!["lo".to_string()],
            _ => vec!["eth0".to_string()],
        };
        let on = EngineersOn::Outside(vec!["tls/10.78.0.1:7447".into()]);
        let err = router_interfaces(&listen(), &on, one_nic)
            .unwrap_err()
            .to_string();
        assert!(err.contains("different interfaces"), "{err}");
    }
}
