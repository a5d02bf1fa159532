//! Set-up shared by the logger's bus tests.

use rigsim_bus::{BusArgs, Node};

/// A node in the test process that is the rig's hub: listens on a free loopback port, connects
/// nowhere. Returns it with its TCP locator, for the processes the test starts.
pub fn hub(name: &str, rig: &str) -> (Node, String) {
    let args = BusArgs {
        rig: rig.to_string(),
        listen: vec!["tcp/127.0.0.1:0".into()],
        connect: vec!["none".into()],
        ..Default::default()
    };
    let node = Node::start(name, &args).unwrap();
    let endpoint = node
        .locators()
        .into_iter()
        .find(|l| l.starts_with("tcp/"))
        .expect("a tcp locator");
    (node, endpoint)
}
