// The kiosk and website page (index.html): the app over content/collection.xml.

import { start } from './app.js';

start(document.getElementById('app'));
