//! The route table: the one place to read who may do what. Every route is registered here
//! with its [`Rule`]; [`Routes`] has no way to add a route without one, and the access
//! layer (`access::enforce`) applies the rule before the handler runs. docs/security.md
//! lists the table; a test walks every entry with every kind of caller.

use axum::Router;
use axum::extract::RawPathParams;
use axum::handler::Handler;
use axum::http::Method;
use axum::middleware::from_fn_with_state;
use axum::response::Redirect;
use axum::routing::{MethodRouter, get, post};
use tower_http::services::ServeDir;

use super::access::enforce;
use crate::auth::role::Role;
use crate::web::{AppState, heavy};

/// Who may use a route.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Anyone: the sign-in page, a station's enrolment link, the static files.
    Public,
    /// Any signed-in person (their own account page, the cell list).
    Person,
    /// A signed-in person with the role, or an admin. Anonymous: the sign-in page.
    Role(Role),
    /// A download for a person with the role: anonymous gets 401, not the sign-in page.
    Export(Role),
    /// `/api/`: a session or a bearer API token of an account with the role; anonymous
    /// gets 401 (JSON).
    Api(Role),
    /// Like `Role`, for a person with any of several roles (or an admin).
    AnyRole(&'static Needs),
    /// Like `Api`, for an account with any of several roles.
    AnyApi(&'static Needs),
    /// An enrolled station of the path's cell: the station screen, its socket, its
    /// sign-in. Any other browser gets the page saying it is not a station.
    Station,
    /// A robot driver's socket: the robot's token is checked in its hello
    /// (docs/protocol.md), not here.
    Robot,
}

impl Rule {
    /// How docs/security.md writes it.
    pub fn describe(self) -> String {
        match self {
            Rule::Public => "anyone".into(),
            Rule::Person => "any signed-in person".into(),
            Rule::Role(role) => role.name().into(),
            Rule::Export(role) => format!("{role} (download: 401 when signed out)"),
            Rule::Api(role) => format!("{role}, or an API token of one"),
            Rule::AnyRole(needs) => needs.name.into(),
            Rule::AnyApi(needs) => format!("{}, or an API token of one", needs.name),
            Rule::Station => "an enrolled station of the cell".into(),
            Rule::Robot => "a robot, by its token in hello".into(),
        }
    }
}

/// Several roles, any of which will do, and how a refusal names them.
#[derive(Debug, PartialEq, Eq)]
pub struct Needs {
    pub roles: &'static [Role],
    pub name: &'static str,
}

/// Work orders (docs/plant.md): engineers plan them, supervisors run the floor by them.
pub const PLANNING: Needs = Needs {
    roles: &[Role::Engineer, Role::Supervisor],
    name: "engineer or supervisor",
};

/// One route of the table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    pub method: Method,
    pub path: &'static str,
    pub rule: Rule,
}

/// What answers a route: a handler per method, or a whole service under a prefix.
enum Answer {
    Handler(Box<MethodRouter<AppState>>),
    Service(Router<AppState>),
}

/// Routes with their rules, turned into the router once the state is there.
#[derive(Default)]
pub struct Routes {
    routes: Vec<Registered>,
}

struct Registered {
    entry: Entry,
    answer: Answer,
    /// The whole page is made off the async threads, bounded ([`heavy::whole_pages`]).
    heavy: bool,
}

impl Routes {
    pub(crate) fn new() -> Routes {
        Routes::default()
    }

    pub(crate) fn get<H, T>(mut self, path: &'static str, rule: Rule, handler: H) -> Routes
    where
        H: Handler<T, AppState>,
        T: 'static,
    {
        self.push(Method::GET, path, rule, get(handler));
        self
    }

    pub(crate) fn post<H, T>(mut self, path: &'static str, rule: Rule, handler: H) -> Routes
    where
        H: Handler<T, AppState>,
        T: 'static,
    {
        self.push(Method::POST, path, rule, post(handler));
        self
    }

    /// A POST whose body may be up to `limit` bytes (uploads); others keep axum's 2 MB.
    pub(crate) fn post_upload<H, T>(
        mut self,
        path: &'static str,
        rule: Rule,
        handler: H,
        limit: usize,
    ) -> Routes
    where
        H: Handler<T, AppState>,
        T: 'static,
    {
        let route = post(handler).layer(axum::extract::DefaultBodyLimit::max(limit));
        self.push(Method::POST, path, rule, route);
        self
    }

    fn push(
        &mut self,
        method: Method,
        path: &'static str,
        rule: Rule,
        route: MethodRouter<AppState>,
    ) {
        self.routes.push(Registered {
            entry: Entry { method, path, rule },
            answer: Answer::Handler(Box::new(route)),
            heavy: false,
        });
    }

    /// A GET of a form's POST URL `path` (the back button, a copied link) sent to `page`,
    /// the page the form is on, instead of a blank 405. `page` names the path's parameters
    /// as `path` does (`/jobs/{job}#task-form`); they are put back as they came, still
    /// percent-encoded.
    pub(crate) fn form_page(self, path: &'static str, rule: Rule, page: &'static str) -> Routes {
        self.get(path, rule, move |params: RawPathParams| async move {
            let to = params.iter().fold(page.to_string(), |to, (name, value)| {
                to.replace(&format!("{{{name}}}"), value)
            });
            Redirect::to(&to)
        })
    }

    /// A folder of files answering every GET under `prefix` (`static_dir`).
    pub(crate) fn service(mut self, prefix: &'static str, rule: Rule, folder: ServeDir) -> Routes {
        let entry = Entry {
            method: Method::GET,
            path: prefix,
            rule,
        };
        let nested = Router::new().nest_service(prefix, folder);
        self.routes.push(Registered {
            entry,
            answer: Answer::Service(nested),
            heavy: false,
        });
        self
    }

    pub(crate) fn merge(mut self, other: Routes) -> Routes {
        self.routes.extend(other.routes);
        self
    }

    /// Every route so far has its whole page made off the async threads, bounded, once
    /// its rule has let the caller in ([`heavy::whole_pages`]).
    pub(crate) fn heavy(mut self) -> Routes {
        for route in &mut self.routes {
            route.heavy = true;
        }
        self
    }

    /// Every route and its rule.
    pub fn table(&self) -> Vec<Entry> {
        self.routes.iter().map(|r| r.entry.clone()).collect()
    }

    /// The router, each route behind the layer that enforces its rule.
    pub(crate) fn into_router(self, state: &AppState) -> Router<AppState> {
        self.routes
            .into_iter()
            .fold(Router::new(), |router, route| {
                let Registered {
                    entry,
                    answer,
                    heavy,
                } = route;
                let rule = from_fn_with_state((state.clone(), entry.rule), enforce);
                let answer = match answer {
                    Answer::Handler(route) if heavy => Answer::Handler(Box::new(
                        route.route_layer(from_fn_with_state(state.clone(), heavy::whole_pages)),
                    )),
                    Answer::Service(nested) if heavy => Answer::Service(
                        nested.route_layer(from_fn_with_state(state.clone(), heavy::whole_pages)),
                    ),
                    answer => answer,
                };
                match answer {
                    Answer::Handler(route) => router.route(entry.path, (*route).route_layer(rule)),
                    Answer::Service(nested) => router.merge(nested.route_layer(rule)),
                }
            })
    }
}
