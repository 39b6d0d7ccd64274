// The editor's page (editor/index.html), as `relume edit` serves it.

import { start } from './app.js';

start(document.getElementById('editor'));
